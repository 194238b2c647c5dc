// An owned POSIX file descriptor. Move-only; not thread-safe.
#ifndef UBSRL_COMMON_IO_UNIQUE_FD_H_
#define UBSRL_COMMON_IO_UNIQUE_FD_H_

#include <unistd.h>

#include <utility>

namespace ubsrl::io {

// Closes its descriptor once: in Close() or, if Close() was not called, in the destructor.
class UniqueFd {
 public:
  UniqueFd() = default;
  explicit UniqueFd(int fd) : fd_(fd) {}
  ~UniqueFd() { Close(); }
  UniqueFd(UniqueFd&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  UniqueFd& operator=(UniqueFd&& other) noexcept {
    if (this != &other) {
      Close();
      fd_ = std::exchange(other.fd_, -1);
    }
    return *this;
  }
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;

  int get() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  // close(2)'s result (errno set on -1); 0 when there was nothing open.
  int Close() {
    if (fd_ < 0) return 0;
    return ::close(std::exchange(fd_, -1));
  }

 private:
  int fd_ = -1;
};

}  // namespace ubsrl::io

#endif  // UBSRL_COMMON_IO_UNIQUE_FD_H_
