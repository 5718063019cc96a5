#include "hubot/pedals/evdev.hpp"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>

namespace hubot::pedals {

namespace {

const char* kind_of(const struct stat& st) {
  return S_ISREG(st.st_mode)    ? "a regular file"
         : S_ISFIFO(st.st_mode) ? "a named pipe"
         : S_ISDIR(st.st_mode)  ? "a folder"
         : S_ISCHR(st.st_mode)  ? "a character device"
                                : "a socket or block device";
}

OpenedDevice refused(int fd, std::string why) {
  close(fd);
  OpenedDevice d;
  d.why = std::move(why);
  return d;
}

}  // namespace

OpenedDevice open_device(const std::string& path, bool pipe) {
  const int fd = open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
    return OpenedDevice{-1, std::string("cannot be opened: ") + std::strerror(errno), {}, {}};
  struct stat st {};
  if (fstat(fd, &st) != 0)
    return refused(fd, std::string("cannot be examined: ") + std::strerror(errno));
  if (pipe) {
    if (!S_ISFIFO(st.st_mode))
      return refused(fd,
                     std::string("is ") + kind_of(st) + ", not the named pipe 'kind: pipe' reads");
    return OpenedDevice{fd, {}, {}, {}};
  }
  int version = 0;
  if (!S_ISCHR(st.st_mode) || ioctl(fd, EVIOCGVERSION, &version) != 0)
    return refused(fd, std::string("is ") + kind_of(st) +
                           " that is not an evdev input device: give /dev/input/event* (or kind: "
                           "pipe for a named pipe of input_event records)");
  OpenedDevice d;
  char name[256] = {};
  if (ioctl(fd, EVIOCGNAME(sizeof name - 1), name) >= 0) d.name = name;
  if (ioctl(fd, EVIOCGRAB, 1) != 0) {
    const int e = errno;
    return refused(
        fd, e == EBUSY
                ? std::string("is grabbed by another program (another hubot, or a desktop tool): "
                              "find it with 'fuser -v " +
                              path + "'")
                : std::string("cannot be grabbed: ") + std::strerror(e));
  }
  unsigned char keys[KEY_MAX / CHAR_BIT + 1] = {};
  if (ioctl(fd, EVIOCGKEY(sizeof keys), keys) < 0)
    return refused(
        fd, std::string("does not say which keys are down (EVIOCGKEY): ") + std::strerror(errno));
  for (int code = 0; code <= KEY_MAX; ++code)
    if (keys[code / CHAR_BIT] & (1u << (code % CHAR_BIT))) d.held.push_back(code);
  d.fd = fd;
  return d;
}

Records read_records(int fd) {
  Records r;
  input_event ev[64];
  for (int reads = 0; reads < 16; ++reads) {  // a device that never pauses: the rest next time
    const ssize_t n = read(fd, ev, sizeof ev);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno == EAGAIN) return r;
    if (n < 0) {
      r.gone = true;  // ENODEV: unplugged
      r.why = std::strerror(errno);
      return r;
    }
    if (n == 0) {
      r.gone = true;
      r.why = "end of input";
      return r;
    }
    if (n % static_cast<ssize_t>(sizeof(input_event)) != 0) {
      ++r.partial;  // never from a device; a pipe may split a record: it is dropped
      continue;
    }
    r.events.insert(r.events.end(), ev, ev + static_cast<std::size_t>(n) / sizeof(input_event));
  }
  return r;
}

}  // namespace hubot::pedals
