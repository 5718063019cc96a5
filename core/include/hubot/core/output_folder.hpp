// Output folders a command may replace: only one it made itself. A command that makes a folder
// leaves a marker in it naming itself; asked to replace a folder (--overwrite), it removes only
// a folder holding its own marker, and never `/`, a home folder, a protected folder (the source
// tree) or one holding it, or a folder holding one of its inputs, marker or not. A removal that
// fails is an error, never ignored.
#pragma once

#include <pwd.h>
#include <sys/types.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <vector>

namespace hubot::files {

/// The marker's file name in a folder a command made; it holds the command's name.
inline constexpr const char* kOutputMarker = ".hubot-output";

namespace detail {

inline std::filesystem::path canonical_or_as_is(const std::filesystem::path& p) {
  std::error_code ec;
  auto c = std::filesystem::weakly_canonical(std::filesystem::absolute(p, ec), ec);
  return ec ? p.lexically_normal() : c;
}

/// `inner` is `outer` or inside it.
inline bool within(const std::filesystem::path& inner, const std::filesystem::path& outer) {
  auto i = inner.begin(), o = outer.begin();
  for (; o != outer.end(); ++o, ++i) {
    if (o->empty()) continue;  // a trailing separator
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

/// Every user's home folder, and $HOME.
inline std::vector<std::filesystem::path> home_folders() {
  std::vector<std::filesystem::path> out;
  if (const char* h = std::getenv("HOME"); h && *h) out.push_back(canonical_or_as_is(h));
  ::setpwent();
  while (const passwd* p = ::getpwent())
    if (p->pw_dir && *p->pw_dir) out.push_back(canonical_or_as_is(p->pw_dir));
  ::endpwent();
  return out;
}

}  // namespace detail

/// Why `command` may not replace `folder` (empty if it may): it is `/` or a home folder; it is
/// or holds one of `protected_folders`; it holds one of `inputs`; or it does not hold the marker
/// `command` left (it is not a folder this command made). Decides only: removes nothing.
inline std::string refuse_folder_replacement(const std::string& folder, const std::string& command,
                                             const std::vector<std::string>& inputs,
                                             const std::vector<std::string>& protected_folders) {
  namespace fs = std::filesystem;
  const fs::path f = detail::canonical_or_as_is(folder);
  if (f == f.root_path()) return folder + ": is the root folder; " + command + " never replaces it";
  for (const auto& home : detail::home_folders())
    if (f == home) return folder + ": is a home folder; " + command + " never replaces it";
  for (const auto& p : protected_folders)
    if (!p.empty() && detail::within(detail::canonical_or_as_is(p), f))
      return folder + ": holds " + p + "; " + command + " never replaces it";
  for (const auto& in : inputs)
    if (!in.empty() && detail::within(detail::canonical_or_as_is(in), f))
      return folder + ": holds the input " + in + "; write the output elsewhere";
  std::ifstream marker(f / kOutputMarker);
  std::string made_by;
  if (!marker || !std::getline(marker, made_by) || made_by != command)
    return folder + ": was not made by " + command + " (no " + kOutputMarker +
           " of its own in it); it replaces only " +
           "a folder it made: remove it yourself, or choose another";
  return {};
}

/// For a command that writes files of its own naming into `folder`: why it may not (empty if it
/// may). With `overwrite`, it replaces files only in a folder it made itself (holding its own
/// marker), or an empty or new one; without, each existing file is refused on its own
/// (refuse_output), and new files may go into any folder.
inline std::string refuse_overwrite_in(const std::string& folder, const std::string& command,
                                       bool overwrite) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!overwrite || !fs::exists(folder, ec) || fs::is_empty(folder, ec)) return {};
  std::ifstream marker(fs::path(folder) / kOutputMarker);
  std::string made_by;
  if (marker && std::getline(marker, made_by) && made_by == command) return {};
  return folder + ": was not made by " + command + " (no " + kOutputMarker +
         " of its own in it); --overwrite " +
         "replaces files only in a folder it made (without it, new files go into any folder)";
}

/// Whether `folder` is new or empty: a folder a command may mark as its own once it has made it.
inline bool new_or_empty(const std::string& folder) {
  std::error_code ec;
  return !std::filesystem::exists(folder, ec) || std::filesystem::is_empty(folder, ec);
}

/// Leaves the marker of `command` in `folder` (which exists); empty, or why it could not.
inline std::string mark_output_folder(const std::string& folder, const std::string& command) {
  std::ofstream out(std::filesystem::path(folder) / kOutputMarker);
  out << command << "\n";
  out.flush();
  return out ? std::string() : folder + ": cannot write its " + kOutputMarker + " marker";
}

/// Removes `folder`, checked by refuse_folder_replacement first; empty, or why it was not
/// (refused, or the removal failed part way: what is left is said).
inline std::string replace_output_folder(const std::string& folder, const std::string& command,
                                         const std::vector<std::string>& inputs,
                                         const std::vector<std::string>& protected_folders) {
  if (std::string why = refuse_folder_replacement(folder, command, inputs, protected_folders);
      !why.empty())
    return why;
  std::error_code ec;
  std::filesystem::remove_all(folder, ec);
  if (ec) return folder + ": could not be removed whole (" + ec.message() + "); what is left stays";
  return {};
}

}  // namespace hubot::files
