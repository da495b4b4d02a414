#include "test_util.h"

#include <sys/wait.h>
#include <unistd.h>

#include "core/atomic_file.h"

namespace vg::test {

CommandResult run_visgrad(const std::string& args) {
  auto dir = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid()) + "-" + std::to_string(std::rand());
  const auto out = dir / ("visgrad-out-" + tag), err = dir / ("visgrad-err-" + tag);
  const std::string cmd = std::string(VISGRAD_BIN) + " " + args + " >" + out.string() + " 2>" + err.string();
  int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text_file(out.string());
  r.err = read_text_file(err.string());
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

}  // namespace vg::test
