#include "io/FileText.h"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "system/InputError.h"

namespace autowpt::io {

std::string readTextFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError(path, "", "", "is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "", fmt::format("cannot be opened: {}", std::strerror(errno)));
  in.seekg(0, std::ios::end);
  const auto size = in.tellg();
  if (size > 0 && static_cast<std::size_t>(size) > kMaxInputBytes)
    throw InputError(path, "", "", fmt::format("is larger than {} bytes", kMaxInputBytes));
  in.seekg(0, std::ios::beg);
  std::ostringstream content;
  content << in.rdbuf();
  if (in.bad()) throw InputError(path, "", "", "could not be read");
  return std::move(content).str();
}

void writeTextFile(const std::string& path, const std::string& text) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path, "", "", fmt::format("cannot be written: {}", std::strerror(errno)));
    out << text;
    out.flush();
    if (!out) throw InputError(path, "", "", "writing failed");
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) throw InputError(path, "", "", fmt::format("cannot be written: {}", ec.message()));
}

}  // namespace autowpt::io
