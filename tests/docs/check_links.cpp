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
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace fs = std::filesystem;

namespace {

// The marker of a file the checker skips. Split here so that this file is not skipped.
const std::string kSkipMarker = std::string("check_links: ") + "skip this file";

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
  std::set<std::string> markdown_names;  // every Markdown file's name in the tree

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
      if (target.starts_with('/')) {
        report(file, line_no, at + 3,
               "absolute link '" + target + "' (a clone elsewhere has none)");
        continue;
      }
      const auto resolved = fs::weakly_canonical(file.parent_path() / target);
      const auto inside = resolved.lexically_relative(root);
      if (inside.empty() || *inside.begin() == "..") {
        report(file, line_no, at + 3, "link '" + target + "' leaves the project");
      } else if (!fs::exists(resolved)) {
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

  // Documents named bare, without a folder (a name ending in .md): some Markdown file of the tree
  // has that name.
  void named_documents(const fs::path& file, const std::string& text, std::size_t line_no) {
    for (std::size_t at = text.find(".md"); at != std::string::npos;
         at = text.find(".md", at + 3)) {
      if (at + 3 < text.size() && path_char(text[at + 3]) && text[at + 3] != '.') continue;
      std::size_t start = at;
      while (start > 0 && path_char(text[start - 1])) --start;
      const std::string name = text.substr(start, at + 3 - start);
      if (name.find('/') != std::string::npos || name == ".md") continue;  // paths: checked above
      if (start >= 2 && text.compare(start - 2, 2, "](") == 0) continue;   // a link: checked above
      if (!markdown_names.contains(name)) {
        report(file, line_no, start + 1,
               "names the document '" + name + "', which the project does not have");
      }
    }
  }

  void file(const fs::path& path) {
    std::ifstream in(path);
    const std::string text{std::istreambuf_iterator<char>(in), {}};
    // A file that quotes broken links on purpose (the checker's own test) says so.
    if (text.find(kSkipMarker) != std::string::npos) return;
    std::istringstream lines(text);
    std::string line;
    const bool markdown = path.extension() == ".md";
    for (std::size_t n = 1; std::getline(lines, line); ++n) {
      if (markdown) links(path, line, n);
      named_paths(path, line, n);
      named_documents(path, line, n);
    }
  }

  // Outputs, history, the broken fixture and the fuzzers' kept inputs (mutated text) are not
  // the project's prose.
  static bool skipped(const fs::directory_entry& e) {
    const std::string name = e.path().filename().string();
    const bool in_test_data = e.path().parent_path().filename() == "data";
    return e.is_directory() && (name == "build" || name == ".git" || name == "node_modules" ||
                                (in_test_data && (name == "links" || name == "fuzz")));
  }

  template <typename F>
  void each_file(F&& f) {
    for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator();
         ++it) {
      if (skipped(*it)) {
        it.disable_recursion_pending();
        continue;
      }
      if (it->is_regular_file()) f(it->path());
    }
  }

  void tree() {
    each_file([&](const fs::path& p) {
      if (p.extension() == ".md") markdown_names.insert(p.filename().string());
    });
    each_file([&](const fs::path& p) {
      if (scanned(p)) file(p);
    });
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
