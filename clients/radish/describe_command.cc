// radish describe MESH...: each mesh's descriptor, through radish-extractor.
#include <cstdio>
#include <filesystem>

#include "absl/flags/flag.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "clients/radish/command.h"
#include "clients/radish/common_flags.h"

namespace radish::cli {

int RunDescribe(const Args& paths) {
  if (paths.empty()) return Fail("describe", "name at least one mesh file", 2);
  absl::StatusOr<v1::DescriptorParams> params = ParamsFromFlags();
  if (!params.ok())
    return Fail("describe", std::string(params.status().message()), 2);
  ExtractorClient client = MakeExtractorClient();
  const bool json = absl::GetFlag(FLAGS_json);
  int failed = 0;
  for (const std::string& path : paths) {
    absl::StatusOr<v1::Descriptor> d = client.DescribeFile(path, *params);
    if (!d.ok()) {
      ++failed;
      std::fprintf(stderr, "%s: %s\n", path.c_str(),
                   std::string(d.status().message()).c_str());
      // Nothing else will get through either.
      if (d.status().code() == absl::StatusCode::kUnavailable) return 1;
      continue;
    }
    const std::string id = std::filesystem::path(path).stem();
    if (json) {
      std::printf(
          "{\"id\": \"%s\", \"version\": \"%s\", \"triangles\": %lu, "
          "\"vertices\": %lu, \"global\": [%s], \"local\": [%s]}\n",
          id.c_str(), d->version().c_str(), d->facts().triangles(),
          d->facts().vertices(), absl::StrJoin(d->global(), ", ").c_str(),
          absl::StrJoin(d->local(), ", ").c_str());
    } else {
      // A baseline's record has G only (L empty).
      std::string local = "";
      if (d->local_size() >= 3) {
        local = absl::StrFormat("  L[0..2] %.4f %.4f %.4f", d->local(0),
                                d->local(1), d->local(2));
      }
      std::printf("%-24s %s  %8lu triangles  G[0..2] %.4f %.4f %.4f%s\n",
                  id.c_str(), d->version().c_str(), d->facts().triangles(),
                  d->global(0), d->global(1), d->global(2), local.c_str());
    }
  }
  return failed > 0 ? 1 : 0;
}

}  // namespace radish::cli
