#include "mrtmp/deploy/supervisor.h"

#include <dirent.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <thread>

namespace mrtmp::deploy {

Supervisor::~Supervisor() {
  if (AnyRunning()) StopAll(std::chrono::milliseconds(2000));
  for (auto& p : pipes_) {
    if (p.fd >= 0) ::close(p.fd);
  }
}

std::size_t Supervisor::Spawn(const ChildSpec& spec) {
  // Everything the child needs is prepared before fork: between fork and exec only
  // async-signal-safe calls are allowed.
  std::vector<std::string> strings{spec.path};
  strings.insert(strings.end(), spec.args.begin(), spec.args.end());
  std::vector<char*> argv;
  for (auto& s : strings) argv.push_back(s.data());
  argv.push_back(nullptr);

  int out[2], status[2];
  if (::pipe2(out, O_CLOEXEC) != 0)
    throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  if (::pipe2(status, O_CLOEXEC) != 0) {
    ::close(out[0]);
    ::close(out[1]);
    throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  }
  // Children never read the terminal (they are in process groups of their own, where a
  // read would stop them; ssh as a launch prefix would).
  const int null_in = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    for (int fd : {out[0], out[1], status[0], status[1], null_in}) ::close(fd);
    throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    ::setpgid(0, 0);  // terminal signals reach the launcher only; it forwards them
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);  // the launcher died before prctl
    sigset_t all;
    sigemptyset(&all);
    ::sigprocmask(SIG_SETMASK, &all, nullptr);
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    ::sigaction(SIGPIPE, &dfl, nullptr);
    if (null_in >= 0) ::dup2(null_in, STDIN_FILENO);
    ::dup2(out[1], STDOUT_FILENO);
    ::dup2(out[1], STDERR_FILENO);
    ::execv(argv[0], argv.data());
    const int err = errno;
    (void)!::write(status[1], &err, sizeof(err));
    ::_exit(127);
  }
  // Also here: a signal to the group may come before the child made it.
  ::setpgid(pid, pid);
  ::close(out[1]);
  ::close(status[1]);
  if (null_in >= 0) ::close(null_in);
  int err = 0;
  ssize_t n;
  do {
    n = ::read(status[0], &err, sizeof(err));
  } while (n < 0 && errno == EINTR);
  ::close(status[0]);
  if (n > 0) {
    ::waitpid(pid, nullptr, 0);
    ::close(out[0]);
    throw std::runtime_error("cannot start " + spec.path + ": " + std::strerror(err));
  }
  ::fcntl(out[0], F_SETFL, ::fcntl(out[0], F_GETFL) | O_NONBLOCK);
  Child c;
  c.spec = spec;
  c.pid = pid;
  c.started = std::chrono::steady_clock::now();
  children_.push_back(std::move(c));
  pipes_.push_back({out[0], {}});
  name_width_ = std::max(name_width_, spec.name.size());
  return children_.size() - 1;
}

void Supervisor::Drain(std::size_t i, bool flush_partial) {
  Pipe& p = pipes_[i];
  if (p.fd < 0) return;
  char buf[4096];
  while (true) {
    const ssize_t n = ::read(p.fd, buf, sizeof(buf));
    if (n > 0) {
      p.partial.append(buf, static_cast<std::size_t>(n));
      continue;
    }
    if (n == 0) {  // the child closed its output
      ::close(p.fd);
      p.fd = -1;
      flush_partial = true;
    }
    break;
  }
  std::string name = children_[i].spec.name;
  name.resize(name_width_, ' ');
  std::size_t start = 0, nl;
  while ((nl = p.partial.find('\n', start)) != std::string::npos) {
    Emit(i, name, p.partial.substr(start, nl - start));
    start = nl + 1;
  }
  p.partial.erase(0, start);
  if (flush_partial && !p.partial.empty()) {
    Emit(i, name, p.partial);
    p.partial.clear();
  }
  out_.flush();
}

void Supervisor::Emit(std::size_t i, const std::string& name, const std::string& line) {
  if (line_hook_) line_hook_(i, line);
  out_ << name << " | " << line << '\n';
}

void Supervisor::Reap(std::vector<std::size_t>& ended) {
  for (std::size_t i = 0; i < children_.size(); ++i) {
    Child& c = children_[i];
    if (!c.running) continue;
    int status = 0;
    struct rusage usage {};
    if (::wait4(c.pid, &status, WNOHANG, &usage) != c.pid) continue;
    c.running = false;
    c.cpu_s = usage.ru_utime.tv_sec + usage.ru_utime.tv_usec * 1e-6 + usage.ru_stime.tv_sec +
              usage.ru_stime.tv_usec * 1e-6;
    c.max_rss_kb = usage.ru_maxrss;
    c.ended = std::chrono::steady_clock::now();
    if (WIFEXITED(status)) c.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) c.term_signal = WTERMSIG(status);
    Drain(i, true);
    ended.push_back(i);
  }
}

std::vector<std::size_t> Supervisor::Poll(std::chrono::milliseconds timeout) {
  std::vector<pollfd> fds;
  std::vector<std::size_t> index;
  for (std::size_t i = 0; i < pipes_.size(); ++i) {
    if (pipes_[i].fd >= 0) {
      fds.push_back({pipes_[i].fd, POLLIN, 0});
      index.push_back(i);
    }
  }
  if (fds.empty()) {
    std::this_thread::sleep_for(timeout);
  } else {
    const int n = ::poll(fds.data(), fds.size(), static_cast<int>(timeout.count()));
    for (int k = 0; n > 0 && k < static_cast<int>(fds.size()); ++k) {
      if (fds[k].revents) Drain(index[k], false);
    }
  }
  std::vector<std::size_t> ended;
  Reap(ended);
  return ended;
}

void Supervisor::SignalAll(int signal) {
  for (const auto& c : children_) {
    // A running child is not yet reaped, so its pid, the group's id, is not reused.
    if (c.running) ::kill(-c.pid, signal);
  }
}

bool Supervisor::AnyRunning() const {
  for (const auto& c : children_) {
    if (c.running) return true;
  }
  return false;
}

bool Supervisor::StopAll(std::chrono::milliseconds grace) {
  SignalAll(SIGTERM);
  const auto deadline = std::chrono::steady_clock::now() + grace;
  while (AnyRunning() && std::chrono::steady_clock::now() < deadline) {
    Poll(std::chrono::milliseconds(50));
  }
  if (!AnyRunning()) return true;
  SignalAll(SIGKILL);
  while (AnyRunning()) Poll(std::chrono::milliseconds(20));
  return false;
}

std::vector<pid_t> FindProcesses(const std::vector<std::vector<std::string>>& runs,
                                 const std::string& comm) {
  std::vector<pid_t> out;
  DIR* proc = ::opendir("/proc");
  if (!proc) return out;
  while (dirent* e = ::readdir(proc)) {
    const pid_t pid = static_cast<pid_t>(std::atol(e->d_name));
    if (pid <= 0 || pid == ::getpid()) continue;
    const std::string dir = "/proc/" + std::string(e->d_name);
    std::ifstream in(dir + "/cmdline", std::ios::binary);
    // Zombies have an empty command line and are gone for good.
    const std::string cmdline = '\0' + std::string((std::istreambuf_iterator<char>(in)), {});
    if (cmdline.size() <= 1) continue;
    bool all = true;
    for (const auto& run : runs) {
      std::string needle(1, '\0');
      for (const auto& a : run) needle += a + '\0';
      all = all && cmdline.find(needle) != std::string::npos;
    }
    if (all && !comm.empty()) {
      std::ifstream c(dir + "/comm");
      std::string name;
      c >> name;
      all = name == comm.substr(0, 15);
    }
    if (all) out.push_back(pid);
  }
  ::closedir(proc);
  return out;
}

}  // namespace mrtmp::deploy
