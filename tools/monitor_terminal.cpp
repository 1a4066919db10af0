#include "tools/monitor_terminal.hpp"

#include <poll.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>

namespace privflock::monitor {

namespace {

std::atomic<bool> g_quit{false};
extern "C" void on_quit_signal(int) { g_quit.store(true); }

void write_all(const std::string& s) {
  const char* p = s.data();
  std::size_t left = s.size();
  while (left > 0) {
    const ssize_t n = ::write(STDOUT_FILENO, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return;
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}

constexpr const char* kEnter = "\x1b[?1049h\x1b[?25l\x1b[H\x1b[2J";  // alternate screen, hide cursor, clear
constexpr const char* kLeave = "\x1b[?25h\x1b[?1049l";                // show cursor, main screen

}  // namespace

struct Terminal::Saved {
  termios mode{};
};

bool Terminal::stdout_is_tty() { return ::isatty(STDOUT_FILENO) == 1; }

Terminal::Terminal() {
  struct sigaction sa {};
  sa.sa_handler = on_quit_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: poll() returns on a signal
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGHUP, &sa, nullptr);
  if (::isatty(STDIN_FILENO) == 1) {
    saved_ = new Saved;
    if (tcgetattr(STDIN_FILENO, &saved_->mode) == 0) {
      termios raw = saved_->mode;
      raw.c_lflag &= ~static_cast<tcflag_t>(ICANON | ECHO);  // ISIG stays: Ctrl-C raises SIGINT
      raw.c_cc[VMIN] = 0;
      raw.c_cc[VTIME] = 0;
      raw_stdin_ = tcsetattr(STDIN_FILENO, TCSANOW, &raw) == 0;
    }
  }
  write_all(kEnter);
}

Terminal::~Terminal() {
  restore();
  delete saved_;
}

void Terminal::restore() {
  if (restored_) return;
  restored_ = true;
  write_all(kLeave);
  if (raw_stdin_) tcsetattr(STDIN_FILENO, TCSANOW, &saved_->mode);
}

int Terminal::width() const {
  winsize ws{};
  if (ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) return ws.ws_col;
  return 80;
}

int Terminal::height() const {
  winsize ws{};
  if (ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_row > 0) return ws.ws_row;
  return 24;
}

void Terminal::draw(const std::string& frame) {
  // Home, then each line followed by clear-to-end-of-line, then clear below:
  // no flicker from clearing the whole screen.
  std::string out = "\x1b[H";
  std::size_t start = 0;
  for (;;) {
    const std::size_t nl = frame.find('\n', start);
    out.append(frame, start, nl == std::string::npos ? std::string::npos : nl - start);
    out += "\x1b[K";
    if (nl == std::string::npos) break;
    out += "\r\n";
    start = nl + 1;
  }
  out += "\x1b[J";
  write_all(out);
}

int Terminal::read_key(int timeout_ms) {
  if (!raw_stdin_ || stdin_gone_) {
    ::poll(nullptr, 0, timeout_ms);
    return -1;
  }
  pollfd p{STDIN_FILENO, POLLIN, 0};
  if (::poll(&p, 1, timeout_ms) <= 0) return -1;
  if (p.revents & (POLLHUP | POLLERR | POLLNVAL)) {
    stdin_gone_ = true;  // the tty went away: stop polling it (it would wake us at once)
    return -1;
  }
  unsigned char c = 0;
  if (::read(STDIN_FILENO, &c, 1) != 1) return -1;
  return c;
}

bool Terminal::quit_requested() { return g_quit.load(); }

}  // namespace privflock::monitor
