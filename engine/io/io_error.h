// Failures of the file system (a full disk, a read-only folder, a vanished directory):
// neither bad input nor a failed simulation. The command line reports them with their own
// exit status (3) and the run summary with status "io_error".
#pragma once

#include <stdexcept>
#include <string>

namespace tvsim {

class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "cannot <what> '<path>': <strerror(err)>"
std::string io_message(const std::string& what, const std::string& path, int err);
[[noreturn]] void throw_io(const std::string& what, const std::string& path, int err);

// Writes all of data to fd (retrying short writes and EINTR). Returns 0, or the errno of
// the failure with *written set to the bytes that did reach the file.
int write_all(int fd, const char* data, std::size_t size, std::size_t* written = nullptr);

}  // namespace tvsim
