#include "quadlasso/io/atomic_file.h"

#include <fcntl.h>
#include <pthread.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include <fmt/format.h>

#include "quadlasso/core/errors.h"

namespace quadlasso {

namespace {

// Registered temporary paths, readable from a signal handler without locks. Files are removed
// before folders.
constexpr int kSlots = 64;
constexpr std::size_t kPathMax = 4096;
char g_paths[kSlots][kPathMax];
bool g_is_folder[kSlots];
std::atomic<bool> g_used[kSlots];
// Set once an output starts being renamed into place (see outputs_committing()).
std::atomic<bool> g_committing{false};
static_assert(std::atomic<bool>::is_always_lock_free, "read by signal handlers");

int register_temporary(const std::string& path, bool folder) {
  if (path.size() >= kPathMax) return -1;
  for (int i = 0; i < kSlots; ++i) {
    bool expected = false;
    if (g_used[i].compare_exchange_strong(expected, true)) {
      std::memcpy(g_paths[i], path.c_str(), path.size() + 1);
      g_is_folder[i] = folder;
      return i;
    }
  }
  return -1;
}

void release(int slot) {
  if (slot >= 0) g_used[slot].store(false);
}

// Holds SIGINT and SIGTERM back while a temporary is created and registered, so that a signal
// cannot arrive when the file exists but the handler does not know it yet.
class SignalsHeld {
 public:
  SignalsHeld() {
    sigset_t s;
    sigemptyset(&s);
    sigaddset(&s, SIGINT);
    sigaddset(&s, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &s, &old_);
  }
  ~SignalsHeld() { pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
  SignalsHeld(const SignalsHeld&) = delete;
  SignalsHeld& operator=(const SignalsHeld&) = delete;

 private:
  sigset_t old_;
};

}  // namespace

bool outputs_committing() noexcept { return g_committing.load(); }

void remove_all_temporaries() noexcept {
  for (int i = 0; i < kSlots; ++i)
    if (g_used[i].load() && !g_is_folder[i]) ::unlink(g_paths[i]);
  for (int i = 0; i < kSlots; ++i)
    if (g_used[i].load() && g_is_folder[i]) ::rmdir(g_paths[i]);
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  namespace fs = std::filesystem;
  const fs::path dest(path_);
  fs::path dir = dest.parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw OutputError(fmt::format("cannot write {}: folder {} does not exist", path_, dir.string()));
  if (fs::is_directory(dest, ec)) throw OutputError(fmt::format("cannot write {}: it is a folder", path_));
  const std::string pattern = (dir / ("." + dest.filename().string() + ".tmp-XXXXXX")).string();
  std::vector<char> buf(pattern.begin(), pattern.end());
  buf.push_back('\0');
  int fd = -1;
  {
    const SignalsHeld held;
    fd = ::mkstemp(buf.data());
    if (fd >= 0) slot_ = register_temporary(buf.data(), false);
  }
  if (fd < 0) throw OutputError(fmt::format("cannot write {}: {}", path_, std::strerror(errno)));
  temp_ = buf.data();
  file_ = ::fdopen(fd, "wb");
  if (!file_) {
    const int err = errno;
    ::close(fd);
    ::unlink(temp_.c_str());
    release(slot_);
    slot_ = -1;
    throw OutputError(fmt::format("cannot write {}: {}", path_, std::strerror(err)));
  }
  // The permissions a plain open would give (mkstemp creates 0600).
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
}

AtomicFile::~AtomicFile() {
  if (file_) std::fclose(file_);
  if (!committed_ && !temp_.empty()) ::unlink(temp_.c_str());
  release(slot_);
}

void AtomicFile::write(std::string_view bytes) {
  if (bytes.empty()) return;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    throw OutputError(fmt::format("cannot write {}: {}", path_, std::strerror(errno)));
}

void AtomicFile::sync() {
  if (std::fflush(file_) != 0 || ::fsync(::fileno(file_)) != 0)
    throw OutputError(fmt::format("cannot write {}: {}", path_, std::strerror(errno)));
}

void AtomicFile::commit() {
  sync();
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (rc != 0) throw OutputError(fmt::format("cannot write {}: {}", path_, std::strerror(errno)));
  g_committing.store(true);
  if (std::rename(temp_.c_str(), path_.c_str()) != 0)
    throw OutputError(fmt::format("cannot write {}: {}", path_, std::strerror(errno)));
  committed_ = true;
}

void write_file_atomically(const std::string& path, std::string_view bytes) {
  AtomicFile f(path);
  f.write(bytes);
  f.commit();
}

TemporaryFolder::TemporaryFolder() {
  std::error_code ec;
  const auto base = std::filesystem::temp_directory_path(ec);
  const std::string pattern = ((ec ? std::filesystem::path("/tmp") : base) / "quadlasso-XXXXXX").string();
  std::vector<char> buf(pattern.begin(), pattern.end());
  buf.push_back('\0');
  bool made = false;
  {
    const SignalsHeld held;
    made = ::mkdtemp(buf.data()) != nullptr;
    if (made) slot_ = register_temporary(buf.data(), true);
  }
  if (!made) throw OutputError(fmt::format("cannot create a temporary folder: {}", std::strerror(errno)));
  path_ = buf.data();
}

TemporaryFolder::~TemporaryFolder() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
  for (int s : file_slots_) release(s);
  release(slot_);
}

std::string TemporaryFolder::file(const std::string& name) {
  std::string p = path_ + "/" + name;
  file_slots_.push_back(register_temporary(p, false));
  return p;
}

}  // namespace quadlasso
