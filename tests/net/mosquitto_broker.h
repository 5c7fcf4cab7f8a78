#pragma once
// A Mosquitto broker of the test's own (Debian's mosquitto): a config file in
// a scratch folder, a free loopback port, persistence in that folder. Stopped
// (and restartable on the same port) by the test; killed when it goes out of
// scope, also when the test fails.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

namespace breathcam::test {

/// A loopback TCP port nobody listens on now.
inline int free_loopback_port() {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  if (s < 0 || ::bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(s, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    if (s >= 0) ::close(s);
    return 0;
  }
  ::close(s);
  return ntohs(a.sin_port);
}

inline bool port_accepts(int port) {
  const int s = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<uint16_t>(port));
  const bool ok = s >= 0 && ::connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  if (s >= 0) ::close(s);
  return ok;
}

class MosquittoBroker {
 public:
  /// `extra`: more configuration lines (e.g. a password file).
  explicit MosquittoBroker(const std::string& dir, const std::string& extra = "")
      : dir_(dir), port_(free_loopback_port()) {
    std::filesystem::create_directories(dir_ + "/db");
    std::ofstream(dir_ + "/mosquitto.conf")
        << "listener " << port_ << " 127.0.0.1\n"
        << "allow_anonymous "
        << (extra.find("password_file") == std::string::npos ? "true" : "false")
        << "\npersistence true\npersistence_location " << dir_
        << "/db/\n"
        // As root, mosquitto would drop to the user "mosquitto", who cannot write here.
        << (::getuid() == 0 ? "user root\n" : "") << "log_dest file " << dir_ << "/mosquitto.log\n"
        << extra;
    start();
  }
  ~MosquittoBroker() { stop(); }
  MosquittoBroker(const MosquittoBroker&) = delete;
  MosquittoBroker& operator=(const MosquittoBroker&) = delete;

  int port() const { return port_; }
  bool running() const { return pid_ > 0; }

  /// Starts the broker (again) on the same port; true once it accepts connections.
  bool start() {
    if (pid_ > 0) return true;
    const std::string conf = dir_ + "/mosquitto.conf";
    pid_ = ::fork();
    if (pid_ == 0) {
      // Its own output (a warning when run as root) in the folder, not in the test's.
      const int fd = ::open((dir_ + "/stderr.log").c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (fd >= 0) ::dup2(fd, 1), ::dup2(fd, 2);
      // Debian puts it in /usr/sbin, which a user's PATH may lack.
      ::execl("/usr/sbin/mosquitto", "mosquitto", "-c", conf.c_str(), static_cast<char*>(nullptr));
      ::execlp("mosquitto", "mosquitto", "-c", conf.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    for (int i = 0; i < 200; ++i) {  // up to 10 s
      if (port_accepts(port_)) return true;
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }

  /// SIGTERM: the broker saves its sessions and retained messages, then exits.
  void stop() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }

 private:
  std::string dir_;
  int port_;
  pid_t pid_ = -1;
};

}  // namespace breathcam::test
