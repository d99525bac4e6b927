#include "latnav/core/AtomicFile.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace latnav::core {

namespace {
std::string osError(const std::string& what, const std::string& path) {
  return what + " '" + path + "': " + std::strerror(errno);
}
}  // namespace

Status writeFileAtomic(const std::string& path, std::string_view contents) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  const std::string tmp = (dir / ("." + target.filename().string() + ".tmp." + std::to_string(::getpid()))).string();
  // The folder is made as `mkdir -p` would, as every command's --out does.
  if (std::error_code ec; !fs::exists(dir, ec)) {
    fs::create_directories(dir, ec);
    if (ec) return makeError("cannot create the folder '" + dir.string() + "' for '" + path + "': " + ec.message());
  }

  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return makeError(osError("cannot create", tmp));
  std::size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string msg = osError("cannot write", tmp);
      ::close(fd);
      ::unlink(tmp.c_str());
      return makeError(msg);
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const std::string msg = osError("cannot fsync", tmp);
    ::close(fd);
    ::unlink(tmp.c_str());
    return makeError(msg);
  }
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string msg = osError("cannot rename to", path);
    ::unlink(tmp.c_str());
    return makeError(msg);
  }
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
  return Ok{};
}

Expected<std::string> readFile(const std::string& path) {
  // A directory opens as a stream on Linux, and reading it throws from inside the stream buffer.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return makeError("cannot read '" + path + "': it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) return makeError(osError("cannot open", path));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return makeError(osError("cannot read", path));
  return ss.str();
}

}  // namespace latnav::core
