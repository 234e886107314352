// amc-monitor convert: a recording from one format into the other (AMC's own,
// MCAP), every record with its receive time and payload bytes unchanged.
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>

#include "amc/common/log.hpp"
#include "amc/monitor/command_support.hpp"
#include "amc/monitor/commands.hpp"
#include "amc/process/node.hpp"
#include "recording.hpp"

namespace amc::monitor {

int convert_command(int argc, const char* const* argv) {
  process::CommandLine cl("amc-monitor convert",
                          "Writes the records of IN into OUT, the format of each by its name: FILE.mcap is MCAP, any\n"
                          "other AMC's own format. Receive times and payload bytes stay as they are; into MCAP, each\n"
                          "sample's own stamp becomes its publish time. MCAP topics are named with --system's prefix.\n"
                          "amc-monitor play reads both formats as they are: converting is for other tools.");
  cl.positional("IN", "a recording of amc-monitor record").positional("OUT", "the file to write (created or truncated)");
  add_system_option(cl);
  cl.parse(argc, argv);
  const auto system = load_system(cl);
  if (!system) return process::exit_usage;
  try {
    if (is_mcap(cl.get("IN")) == is_mcap(cl.get("OUT"))) {
      throw std::invalid_argument("IN and OUT are of the same format (FILE.mcap is MCAP, any other name AMC's)");
    }
    AnyRecordReader in(cl.get("IN"), system->dds.topic_prefix);
    AnyRecordWriter out(cl.get("OUT"), system->dds.topic_prefix);
    Record r;
    while (in.next(r)) {
      const TopicEntry* t = in.topic_of(r);
      if (t == nullptr) {
        throw std::runtime_error(cl.get("IN") + ": record " + std::to_string(in.index() - 1) + " is on topic '" +
                                 r.topic + "', not an AMC topic below the prefix '" + system->dds.topic_prefix + "'");
      }
      const auto stamp = t->stamp_of(r.payload);
      if (!stamp) {
        throw std::runtime_error(cl.get("IN") + ": record " + std::to_string(in.index() - 1) + " on '" + r.topic +
                                 "' is not a serialized " + t->type_name);
      }
      out.write(r.time_ns, *stamp, *t, r.payload);
    }
    out.close();
    std::fprintf(stderr, "converted %llu records (%llu payload bytes) from %s into %s\n",
                 static_cast<unsigned long long>(out.records()), static_cast<unsigned long long>(out.bytes()),
                 cl.get("IN").c_str(), cl.get("OUT").c_str());
  } catch (const std::invalid_argument& e) {
    log::error(e.what());
    return process::exit_usage;
  } catch (const std::exception& e) {
    log::error(e.what());
    return 1;
  }
  return 0;
}

}  // namespace amc::monitor
