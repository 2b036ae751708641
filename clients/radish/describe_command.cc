// radish describe MESH...: each mesh's descriptor, through radish-extractor.
//
// Exit status: 0 done; 1 a mesh failed or the extractor could not be
// reached (the other meshes still go on, but not past an unreachable
// extractor); 2 bad usage.
#include <filesystem>
#include <string>

#include "absl/strings/str_format.h"
#include "clients/radish/cli_common.h"
#include "clients/radish/commands.h"
#include "clients/radish/json_line.h"

namespace radish::cli {

int RunDescribe(const CommonOptions& options, const Args& paths,
                const CommandIo& io) {
  if (paths.empty())
    return Fail(io, "describe", "name at least one mesh file", 2);
  // No index to ask: --profile, or the default.
  absl::StatusOr<ChosenProfile> chosen =
      ChooseProfile(options.profile, nullptr);
  if (!chosen.ok())
    return Fail(io, "describe", std::string(chosen.status().message()), 2);
  absl::StatusOr<v1::DescriptorParams> params =
      ParamsFrom(options.profile, *chosen);
  if (!params.ok())
    return Fail(io, "describe", std::string(params.status().message()), 2);
  ExtractorClient client = MakeExtractorClient(options, *chosen);
  int failed = 0;
  for (const std::string& path : paths) {
    absl::StatusOr<v1::Descriptor> d = client.DescribeFile(path, *params);
    if (!d.ok()) {
      ++failed;
      io.err << path << ": " << d.status().message() << "\n";
      // Nothing else will get through either.
      if (d.status().code() == absl::StatusCode::kUnavailable) return 1;
      continue;
    }
    const std::string id = std::filesystem::path(path).stem();
    if (options.json) {
      Json global = Json::array(), local = Json::array();
      for (float v : d->global()) global.push_back(ShortestDouble(v));
      for (float v : d->local()) local.push_back(ShortestDouble(v));
      const Json line = {{"id", id},
                         {"version", d->version()},
                         {"triangles", d->facts().triangles()},
                         {"vertices", d->facts().vertices()},
                         {"global", std::move(global)},
                         {"local", std::move(local)}};
      io.out << JsonLine(line) << "\n";
    } else {
      // A baseline's record has G only (L empty).
      std::string local = "";
      if (d->local_size() >= 3) {
        local = absl::StrFormat("  L[0..2] %.4f %.4f %.4f", d->local(0),
                                d->local(1), d->local(2));
      }
      io.out << absl::StrFormat(
          "%-24s %s  %8lu triangles  G[0..2] %.4f %.4f %.4f%s\n", id,
          d->version(), d->facts().triangles(), d->global(0), d->global(1),
          d->global(2), local);
    }
  }
  return failed > 0 ? 1 : 0;
}

}  // namespace radish::cli
