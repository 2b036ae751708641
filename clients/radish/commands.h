// The CLI's subcommands, as functions of the radish_cli library: each takes
// its options (options.h; main.cc fills them from the flags), its positional
// arguments (after the command name) and where to write, and returns the
// process exit status: 0 success, 1 a failure at run time, 2 bad usage (and
// ingest's 130, interrupted). Results go to `io.out`, errors, notes and hints
// to `io.err`; none of them reads a flag.
#ifndef RADISH_CLIENTS_RADISH_COMMANDS_H_
#define RADISH_CLIENTS_RADISH_COMMANDS_H_

#include <ostream>
#include <string>
#include <vector>

#include "clients/radish/options.h"

namespace radish::cli {

using Args = std::vector<std::string>;

struct CommandIo {
  std::ostream& out;
  std::ostream& err;
  // `out` is a terminal: ingest draws a progress bar there.
  bool out_is_terminal = false;
};

int RunIngest(const IngestOptions& options, const Args& paths,
              const CommandIo& io);
int RunQuery(const QueryOptions& options, const Args& args,
             const CommandIo& io);
int RunEval(const EvalOptions& options, const Args& args, const CommandIo& io);
int RunPlot(const CommonOptions& options, const Args& files,
            const CommandIo& io);
int RunRender(const RenderOptions& options, const Args& paths,
              const CommandIo& io);
int RunStats(const CommonOptions& options, const Args& args,
             const CommandIo& io);
int RunDelete(const CommonOptions& options, const Args& ids,
              const CommandIo& io);
int RunDescribe(const CommonOptions& options, const Args& paths,
                const CommandIo& io);
int RunList(const ListOptions& options, const Args& args, const CommandIo& io);
int RunExport(const CommonOptions& options, const Args& args,
              const CommandIo& io);
int RunImport(const ImportOptions& options, const Args& args,
              const CommandIo& io);

// Writes "radish COMMAND: message" to io.err and returns `code`.
int Fail(const CommandIo& io, const char* command, const std::string& message,
         int code);

}  // namespace radish::cli

#endif  // RADISH_CLIENTS_RADISH_COMMANDS_H_
