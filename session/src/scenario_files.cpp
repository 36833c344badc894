// The files of a scenario's folder a page may fetch: the meshes its robots' URDFs draw.

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "mrs/session/protocol.hpp"

namespace mrs::session {
namespace {

namespace fs = std::filesystem;

/// The scenario file's folder, as the file system has it (links followed).
fs::path scenario_dir(const config::Scenario& s) {
  std::error_code ec;
  auto dir = fs::weakly_canonical(fs::absolute(fs::path(s.file), ec).parent_path(), ec);
  return ec ? fs::path() : dir;
}

bool plain_path(std::string_view p) {
  if (p.empty() || p.front() == '/' || p.find("..") != std::string_view::npos ||
      p.find("//") != std::string_view::npos || p.find("/.") != std::string_view::npos ||
      p.front() == '.')
    return false;
  return std::all_of(p.begin(), p.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '/' ||
           c == '-';
  });
}

bool mesh_kind(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".stl" || ext == ".dae";
}

/// `file` relative to `dir` when it lies under it (both as the file system has them).
std::optional<std::string> under(const fs::path& dir, const fs::path& file) {
  if (dir.empty()) return std::nullopt;
  std::error_code ec;
  const auto real = fs::weakly_canonical(file, ec);
  if (ec) return std::nullopt;
  const auto rel = real.lexically_relative(dir);
  if (rel.empty() || *rel.begin() == "..") return std::nullopt;
  return rel.generic_string();
}

}  // namespace

std::optional<std::string> mesh_url(const config::Scenario& s, const std::string& urdf,
                                    const std::string& mesh) {
  std::string name = mesh;
  constexpr std::string_view kFile = "file://";
  if (name.starts_with(kFile)) name = name.substr(kFile.size());
  if (name.empty() || name.find("://") != std::string::npos) return std::nullopt;
  const auto dir = scenario_dir(s);
  fs::path urdf_path(urdf);
  if (urdf_path.is_relative()) urdf_path = dir / urdf_path;
  fs::path file(name);
  if (file.is_relative()) file = urdf_path.parent_path() / file;
  const auto rel = under(dir, file);
  if (!rel || !plain_path(*rel) || !mesh_kind(*rel)) return std::nullopt;
  std::error_code ec;
  if (!fs::is_regular_file(dir / *rel, ec)) return std::nullopt;
  return "files/" + *rel;
}

std::optional<fs::path> scenario_file(const config::Scenario& s, std::string_view rel) {
  if (!plain_path(rel) || !mesh_kind(fs::path(rel))) return std::nullopt;
  const auto dir = scenario_dir(s);
  const auto inside = under(dir, dir / fs::path(rel));
  if (!inside) return std::nullopt;
  std::error_code ec;
  const auto file = dir / *inside;
  if (!fs::is_regular_file(file, ec)) return std::nullopt;
  return file;
}

}  // namespace mrs::session
