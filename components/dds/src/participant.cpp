#include "amc/dds/participant.hpp"

#include "amc/common/clock.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include <amc/msg/commonTypeObject.h>
#include <amc/msg/estimatorTypeObject.h>
#include <amc/msg/mpcTypeObject.h>
#include <amc/msg/robotTypeObject.h>
#include <amc/msg/statusTypeObject.h>
#include <amc/msg/supervisorTypeObject.h>

#include <time.h>

#include <tinyxml2.h>

#include <set>
#include <sstream>

#include "amc/common/log.hpp"

namespace amc::dds {
namespace {

using fdds::DomainParticipantFactory;

std::mutex g_profiles_mutex;
std::set<std::filesystem::path> g_loaded_profiles;

// Fast DDS only says "Error parsing" for a malformed file. Parse it with
// the same XML library first, so the error says where and what.
std::string xml_problem(const std::filesystem::path& file) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(file.c_str()) != tinyxml2::XML_SUCCESS) {
    // ErrorStr() reads "Error=NAME ErrorID=N (0xN) Line number=L: detail"; keep NAME and detail.
    const std::string detail = doc.ErrorStr();
    const auto colon = detail.find(": ", detail.find("Line number="));
    return file.string() + ":" + std::to_string(doc.ErrorLineNum()) + ": malformed XML: " + doc.ErrorName() +
           (colon == std::string::npos ? "" : " (" + detail.substr(colon + 2) + ")");
  }
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (!root || (std::string_view(root->Name()) != "dds" && std::string_view(root->Name()) != "profiles")) {
    return file.string() + ": not a Fast DDS XML profiles file (the root element must be <dds> or <profiles>)";
  }
  return {};
}

}  // namespace

std::uint64_t monotonic_ns() { return amc::monotonic_ns(); }

void register_type_objects() {
  static std::once_flag once;
  std::call_once(once, [] {
    registercommonTypes();
    registerrobotTypes();
    registermpcTypes();
    registersupervisorTypes();
    registerstatusTypes();
    registerestimatorTypes();
  });
}

void load_profiles(const std::filesystem::path& file) {
  std::lock_guard lock(g_profiles_mutex);
  std::error_code ec;
  const auto canonical = std::filesystem::weakly_canonical(file, ec);
  const auto& key = ec ? file : canonical;
  if (g_loaded_profiles.count(key)) return;
  if (!std::filesystem::is_regular_file(file)) {
    throw DdsError(file.string() + ": DDS profiles file not found");
  }
  if (const std::string problem = xml_problem(file); !problem.empty()) throw DdsError(problem);
  auto* factory = DomainParticipantFactory::get_instance();
  // Reads the environment's default profiles first (FASTRTPS_DEFAULT_PROFILES_FILE):
  // without this call Fast DDS may load them later and override ours.
  factory->load_profiles();
  if (factory->load_XML_profiles_file(file.string()) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(file.string() + ": Fast DDS refused the profiles (an unknown element or value; its log above says which)");
  }
  g_loaded_profiles.insert(key);
}

Participant::Participant(Settings settings, std::string_view name, fdds::DomainParticipantListener* listener)
    : settings_(std::move(settings)) {
  if (settings_.domain_id < 0 || settings_.domain_id > 232) {
    throw DdsError("DDS domain id " + std::to_string(settings_.domain_id) + " is outside [0, 232]");
  }
  load_profiles(settings_.profiles_file);
  register_type_objects();
  auto* factory = DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(settings_.participant_profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(settings_.profiles_file.string() + ": no participant profile '" + settings_.participant_profile +
                   "'");
  }
  qos.name(std::string(name));
  participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(settings_.domain_id), qos, listener,
                                             listener ? fdds::StatusMask::none() : fdds::StatusMask::all());
  if (!participant_) {
    throw DdsError("could not create DDS participant '" + std::string(name) + "' on domain " +
                   std::to_string(settings_.domain_id) + " with profile '" + settings_.participant_profile + "'");
  }
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (!publisher_ || !subscriber_) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw DdsError("could not create the DDS publisher/subscriber of '" + std::string(name) + "'");
  }
  log::debug("DDS participant '", name, "' up on domain ", settings_.domain_id, " (profile ",
             settings_.participant_profile, ")");
}

Participant::~Participant() {
  if (!participant_) return;
  participant_->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

std::string Participant::guid_prefix() const {
  std::ostringstream s;
  s << participant_->guid().guidPrefix;
  return s.str();
}

std::string Participant::topic_name(std::string_view topic) const {
  if (settings_.topic_prefix.empty()) return std::string(topic);
  return settings_.topic_prefix + "/" + std::string(topic);
}

fdds::Topic* Participant::find_or_create_topic(const std::string& full_name, fdds::TypeSupport type) {
  std::lock_guard lock(mutex_);
  if (auto it = topics_.find(full_name); it != topics_.end()) return it->second;
  const std::string type_name = type.get_type_name();
  // No XTypes TypeInformation (PID 0x75) in our endpoints' discovery data:
  // Cyclone DDS 0.10 refuses Fast DDS 2.9's encoding of it as invalid and
  // drops the whole endpoint, so a Cyclone reader never matched (test/interop;
  // Cyclone logs "pid 75 (TYPE_INFORMATION) invalid"). The TypeObject (PID
  // 0x72) is still sent, the samples are unchanged, and Fast DDS peers match
  // as before (every DDS test here runs between them).
  type->auto_fill_type_information(false);
  if (!participant_->find_type(type_name).empty() || type.register_type(participant_) == ReturnCode_t::RETCODE_OK) {
    fdds::Topic* t = participant_->create_topic(full_name, type_name, fdds::TOPIC_QOS_DEFAULT);
    if (!t) throw DdsError("could not create DDS topic '" + full_name + "' of type " + type_name);
    topics_.emplace(full_name, t);
    return t;
  }
  throw DdsError("could not register DDS type " + type_name);
}

fdds::DataWriter* Participant::create_writer(fdds::Topic* topic, std::string_view profile) {
  fdds::DataWriterQos qos;
  if (publisher_->get_datawriter_qos_from_profile(std::string(profile), qos) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(settings_.profiles_file.string() + ": no data_writer profile '" + std::string(profile) + "'");
  }
  fdds::DataWriter* w = publisher_->create_datawriter(topic, qos);
  if (!w) throw DdsError("could not create a DDS writer on '" + topic->get_name() + "'");
  return w;
}

fdds::DataReader* Participant::create_reader(fdds::Topic* topic, std::string_view profile,
                                             fdds::DataReaderListener* listener, ReaderHistory history) {
  fdds::DataReaderQos qos;
  if (subscriber_->get_datareader_qos_from_profile(std::string(profile), qos) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(settings_.profiles_file.string() + ": no data_reader profile '" + std::string(profile) + "'");
  }
  if (history == ReaderHistory::keep_all) qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  // The listener only needs data_available; other statuses are polled.
  fdds::DataReader* r = subscriber_->create_datareader(
      topic, qos, listener, listener ? fdds::StatusMask::data_available() : fdds::StatusMask::none());
  if (!r) throw DdsError("could not create a DDS reader on '" + topic->get_name() + "'");
  return r;
}

void Participant::delete_writer(fdds::DataWriter* w) { publisher_->delete_datawriter(w); }

void Participant::delete_reader(fdds::DataReader* r) { subscriber_->delete_datareader(r); }

}  // namespace amc::dds
