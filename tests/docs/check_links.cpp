// Checks that the project's files point only at what exists: every relative link of a Markdown
// file ([text](target), resolved against the file's folder, anchors dropped) and every path of
// the project a file names (`config/...`, `docs/...`, `tests/...`: a file with an extension, or a
// folder written with its final slash), found from the file's folder or any above it up to the
// root (CMake lists, includes of tests) or in a module's public include folder
// (`sim/world_model.hpp`).
// Prints each broken one as `file:line:column: ...` and exits 1; 0 when all exist.
//   mrs_check_links ROOT
// The tests run it on the source tree, and on tests/data/links, where one link is broken.

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

namespace fs = std::filesystem;

namespace {

// The project's top-level folders: a path starting with one of these names a file of ours.
constexpr std::array<std::string_view, 13> kTopLevel = {
    "actors/", "app/",     "bench/",   "cmake/", "config/", "core/", "deduction/",
    "docs/",   "planner/", "scripts/", "sim/",   "tests/",  ".ci/"};

bool scanned(const fs::path& p) {
  const std::string name = p.filename().string();
  const std::string ext = p.extension().string();
  return ext == ".md" || ext == ".yaml" || ext == ".yml" || ext == ".hpp" || ext == ".cpp" ||
         ext == ".cmake" || ext == ".json" || ext == ".js" || ext == ".html" ||
         name == "CMakeLists.txt" || name == "Makefile" ||
         p.parent_path().filename() == "scripts" ||
         (p.parent_path().filename() == ".ci" && name == "run");
}

bool path_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' ||
         c == '/';
}

struct Checker {
  fs::path root;
  int broken = 0;

  void report(const fs::path& file, std::size_t line, std::size_t column, const std::string& what) {
    std::cout << fs::relative(file, root).string() << ':' << line << ':' << column << ": " << what
              << '\n';
    ++broken;
  }

  // [text](target) links; only relative ones (no scheme, no pure anchor, no mail).
  void links(const fs::path& file, const std::string& text, std::size_t line_no) {
    for (std::size_t at = text.find("]("); at != std::string::npos; at = text.find("](", at + 2)) {
      const auto end = text.find(')', at + 2);
      if (end == std::string::npos) break;
      if (std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '`') % 2 == 1) {
        continue;  // inside inline code: `f([](Reply<R> r) {...})`
      }
      std::string target = text.substr(at + 2, end - at - 2);
      if (const auto space = target.find(' '); space != std::string::npos)
        target.resize(space);  // "title"
      if (target.empty() || target[0] == '#' || target.find("://") != std::string::npos ||
          target.starts_with("mailto:")) {
        continue;
      }
      if (const auto hash = target.find('#'); hash != std::string::npos) target.resize(hash);
      if (!fs::exists(file.parent_path() / target)) {
        report(file, line_no, at + 3, "broken link '" + target + "' (no such file)");
      }
    }
  }

  // `p` from `dir` or any folder above it up to the root.
  bool exists_from(fs::path dir, const std::string& p) const {
    for (;; dir = dir.parent_path()) {
      if (fs::exists(dir / p)) return true;
      if (dir == root || !dir.has_parent_path() || dir == dir.parent_path()) return false;
    }
  }

  // Paths of the project named in the text: a top-level folder, then path characters, not
  // inside a longer path (in `mrs/sim/workcell.hpp` no path starts at `sim/`). Patterns with
  // placeholders (`<module>`, `*`, `...`) are skipped.
  void named_paths(const fs::path& file, const std::string& text, std::size_t line_no) {
    for (const auto top : kTopLevel) {
      for (std::size_t at = text.find(top); at != std::string::npos; at = text.find(top, at + 1)) {
        if (at > 0 && (path_char(text[at - 1]) || text[at - 1] == '$' || text[at - 1] == '{'))
          continue;
        std::size_t end = at;
        while (end < text.size() && path_char(text[end])) ++end;
        if (end < text.size() &&
            (text[end] == '<' || text[end] == '*' || text[end] == '{' || text[end] == '$')) {
          continue;
        }
        std::string p = text.substr(at, end - at);
        while (!p.empty() && (p.back() == '.' || p.back() == '-'))
          p.pop_back();  // end of a sentence
        if (p.find("...") != std::string::npos || p == top) continue;
        const auto last = p.substr(p.rfind('/', p.size() - 2) + 1);
        if (!p.ends_with('/') && last.find('.') == std::string::npos)
          continue;  // prose: "sim/wall"
        const auto module = p.substr(0, p.find('/'));
        if (!exists_from(file.parent_path(), p) &&
            !fs::exists(root / module / "include" / "mrs" / p)) {
          report(file, line_no, at + 1, "names '" + p + "', which does not exist");
        }
      }
    }
  }

  void file(const fs::path& path) {
    std::ifstream in(path);
    std::string line;
    const bool markdown = path.extension() == ".md";
    for (std::size_t n = 1; std::getline(in, line); ++n) {
      if (markdown) links(path, line, n);
      named_paths(path, line, n);
    }
  }

  void tree() {
    for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator();
         ++it) {
      const std::string name = it->path().filename().string();
      if (it->is_directory() &&
          (name == "build" || name == ".git" || name == "node_modules" ||
           (name == "links" && it->path().parent_path().filename() == "data"))) {
        it.disable_recursion_pending();  // outputs, history, and the broken fixture
        continue;
      }
      if (it->is_regular_file() && scanned(it->path())) file(it->path());
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2 || !fs::is_directory(argv[1])) {
    std::cerr << "usage: mrs_check_links ROOT (the source tree)\n";
    return 2;
  }
  Checker c{fs::canonical(argv[1])};
  c.tree();
  if (c.broken > 0) {
    std::cout << c.broken << " broken link(s) or path(s)\n";
    return 1;
  }
  std::cout << "every link and named path exists\n";
  return 0;
}
