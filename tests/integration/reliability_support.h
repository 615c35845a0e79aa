#pragma once
// Running the `quadlasso` command under controlled faults (environment, file-size limit, no
// permission override for root, signals), for the bad-input and fault tests.

#include <sys/types.h>

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "integration/support.h"

namespace quadlasso::test {

struct SpawnOptions {
  //! Variables set (or, with an empty value, removed) in the command's environment.
  std::map<std::string, std::string> env;
  //! RLIMIT_FSIZE for the command: a write that makes a file larger fails part-way.
  std::optional<long> file_size_limit;
  //! Run without the capabilities that let root ignore file permissions, so that chmod applies.
  //! Only meaningful when file_permissions_can_apply() is true.
  bool obey_permissions = false;
};

//! A running command; its standard output and error go to files.
struct Spawned {
  pid_t pid = -1;
  std::string out_path, err_path;
};

Spawned spawn_cli(const std::vector<std::string>& args, const SpawnOptions& opt = {});
//! Waits for a spawned command; exit_code is 128+signal when it was killed by a signal.
RunResult wait_cli(const Spawned& s);
RunResult run_cli_with(const std::vector<std::string>& args, const SpawnOptions& opt);

//! Whether permission bits can be made to apply to the command: true for an ordinary user, and
//! for root when it may drop CAP_DAC_OVERRIDE / CAP_DAC_READ_SEARCH from the child (checked by
//! really trying to read a mode-000 file). `why` says what was found when false.
bool file_permissions_can_apply(std::string* why = nullptr);

//! Whether this process may mount a small tmpfs (root with CAP_SYS_ADMIN, in its own mount
//! namespace so that nothing outlives the test process).
bool can_mount_tmpfs(std::string* why = nullptr);
//! Mounts a tmpfs of `bytes` on `dir` (in this process's private mount namespace); false on error.
bool mount_tmpfs(const std::string& dir, long bytes, std::string* why = nullptr);
void unmount(const std::string& dir);

//! The names in a folder (no "." or ".."), sorted.
std::vector<std::string> list_dir(const std::string& dir);
//! Names in `dir` that look like quadlasso temporaries (".NAME.tmp-XXXXXX").
std::vector<std::string> temporaries_in(const std::string& dir);

//! Writes an executable shell script.
void write_script(const std::string& path, const std::string& body);

//! Sleeps for `ms` milliseconds.
void sleep_ms(int ms);

}  // namespace quadlasso::test
