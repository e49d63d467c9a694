#include "engine/formats/atomic_file.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <unistd.h>

#include "engine/core/error.hpp"

namespace strapgrav {

void write_file_atomically(const std::string& path, std::string_view content) {
  // The temporary is named after the target and this process, so two
  // writers of the same file do not share one.
  const std::string tmp = std::string(path).append(".tmp.").append(std::to_string(::getpid()));
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw InputError(path + ": cannot create: " + std::strerror(errno));
  const bool written = std::fwrite(content.data(), 1, content.size(), f) == content.size();
  const int write_errno = errno;
  const bool closed = std::fclose(f) == 0;
  if (!written || !closed) {
    std::remove(tmp.c_str());
    throw InputError(path + ": write failed: " + std::strerror(written ? errno : write_errno));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw InputError(path + ": cannot rename the written file into place: " + ec.message());
  }
}

}  // namespace strapgrav
