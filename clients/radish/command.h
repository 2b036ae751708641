// The CLI's subcommands: one file each, registered in main.cc's table.
// Each takes its positional arguments (after the command name) and returns
// the process exit status: 0 success, 1 a failure at run time, 2 bad usage.
#ifndef RADISH_CLIENTS_RADISH_COMMAND_H_
#define RADISH_CLIENTS_RADISH_COMMAND_H_

#include <string>
#include <vector>

namespace radish::cli {

using Args = std::vector<std::string>;

struct Command {
  const char* name;
  const char* synopsis;  // one line for the usage text
  int (*run)(const Args& args);
};

int RunDescribe(const Args& args);
int RunRender(const Args& args);
int RunEval(const Args& args);
int RunPlot(const Args& args);
int RunIngest(const Args& args);
int RunQuery(const Args& args);
int RunStats(const Args& args);
int RunDelete(const Args& args);

// Prints "radish NAME: message" to stderr and returns `code`.
int Fail(const char* command, const std::string& message, int code);

}  // namespace radish::cli

#endif  // RADISH_CLIENTS_RADISH_COMMAND_H_
