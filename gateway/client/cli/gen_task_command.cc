#include "gateway/client/cli/gen_task_command.h"

#include <cstdio>

#include "common/status/status.h"
#include "gateway/client/cli/exit_status.h"
#include "gateway/client/cli/write_file.h"
#include "gateway/client/gen_task.h"

namespace cellplan::client::cli {

int RunGenTask(int n, uint64_t seed, const std::string& format, const std::string& out,
               const std::string& layout) {
  try {
    v1::Task task = GenerateDemoTask(
        {n, seed, layout == "random" ? TrayLayout::kRandom : TrayLayout::kGrid});
    std::string text = format == "txt" ? TaskToText(task) : TaskToYaml(task);
    if (out.empty()) {
      std::fwrite(text.data(), 1, text.size(), stdout);
      return kExitOk;
    }
    return WriteFile(out, text) ? kExitOk : kExitOther;
  } catch (const StatusError& e) {
    PrintError(e.status());
    return kExitBadInput;
  }
}

}  // namespace cellplan::client::cli
