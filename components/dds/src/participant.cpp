#include "amc/dds/participant.hpp"

#include "amc/common/clock.hpp"
#include "amc/dds/security.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>

#include <amc/msg/commonTypeObject.h>
#include <amc/msg/estimatorTypeObject.h>
#include <amc/msg/mpcTypeObject.h>
#include <amc/msg/robotTypeObject.h>
#include <amc/msg/statusTypeObject.h>
#include <amc/msg/supervisorTypeObject.h>

#include <time.h>

#include <tinyxml2.h>

#include <cstdlib>
#include <map>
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

// The authentication handshake sends a participant's certificate, its signed
// permissions and its discovery data in one RTPS message of about 4 KB, which
// Fast DDS never fragments: with a transport's maxMessageSize below it the
// handshake fails ("Cannot serialize ParticipantGenericMessage") and nobody
// matches. The security profile says how large messages may then be.
constexpr const char* udp_message_size_property = "amc.security.udp_max_message_size";

void raise_udp_message_size(fdds::DomainParticipantQos& qos, std::uint32_t size) {
  using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
  for (auto& t : qos.transport().user_transports) {
    const auto* udp = dynamic_cast<const UDPv4TransportDescriptor*>(t.get());
    if (!udp || udp->maxMessageSize >= size) continue;
    auto copy = std::make_shared<UDPv4TransportDescriptor>(*udp);  // the profile's descriptor is shared: change a copy
    copy->maxMessageSize = size;
    t = copy;
  }
}

// With DDS Security, a participant that fails the handshake stays invisible
// to every AMC topic; this says so in the component's log, once per
// participant, so an operator sees that someone with foreign credentials tries.
class AuthenticationLog final : public fdds::DomainParticipantListener {
 public:
  explicit AuthenticationLog(std::string own) : own_(std::move(own)) {}
  void on_participant_discovery(fdds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    std::lock_guard lock(mutex_);
    names_[info.info.m_guid.guidPrefix] = info.info.m_participantName.to_string();
  }
  void onParticipantAuthentication(fdds::DomainParticipant*,
                                   eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::ParticipantAuthenticationInfo::UNAUTHORIZED_PARTICIPANT) return;
    std::lock_guard lock(mutex_);
    if (!refused_.insert(info.guid.guidPrefix).second) return;
    std::ostringstream prefix;
    prefix << info.guid.guidPrefix;
    const auto name = names_.find(info.guid.guidPrefix);
    log::warn("DDS Security: ", own_, " refused participant ", prefix.str(),
              name == names_.end() ? std::string() : " ('" + name->second + "')",
              " at authentication: it has no credentials, none of this system's CAs, or it refused ours");
  }

 private:
  std::string own_;
  std::mutex mutex_;
  std::map<eprosima::fastrtps::rtps::GuidPrefix_t, std::string> names_;
  std::set<eprosima::fastrtps::rtps::GuidPrefix_t> refused_;
};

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
  if (!settings_.security.profile.empty()) {
    add_security(qos, name);
    if (!listener) {
      authentication_log_ = std::make_unique<AuthenticationLog>(std::string(name));
      listener = authentication_log_.get();
    }
  }
  participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(settings_.domain_id), qos, listener,
                                             listener ? fdds::StatusMask::none() : fdds::StatusMask::all());
  if (!participant_) {
    throw DdsError("could not create DDS participant '" + std::string(name) + "' on domain " +
                   std::to_string(settings_.domain_id) + " with profile '" + settings_.participant_profile + "'" +
                   (identity_.empty() ? std::string()
                                      : " and DDS Security as identity '" + identity_ + "' (Fast DDS's log above says why)"));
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

void Participant::add_security(fdds::DomainParticipantQos& qos, std::string_view name) {
  const SecuritySettings& sec = settings_.security;
  std::optional<Identity> identity = sec.identity.empty() ? default_identity(name) : parse_identity(sec.identity);
  if (!identity) {
    std::string known;
    for (Identity i : all_identities) known += (known.empty() ? "" : ", ") + std::string(to_string(i));
    throw DdsError(sec.identity.empty()
                       ? "participant '" + std::string(name) + "' has no identity of its own for DDS Security: give one (" + known + ")"
                       : "no identity '" + sec.identity + "' (the identities are " + known + ")");
  }
  auto* factory = DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos secure;
  if (factory->get_participant_qos_from_profile(sec.profile, secure) != ReturnCode_t::RETCODE_OK) {
    throw DdsError(settings_.profiles_file.string() + ": no participant profile '" + sec.profile +
                   "' (the security profile)");
  }
  bool has_plugin = false;
  unsigned long udp_message_size = 0;
  for (const auto& p : secure.properties().properties()) {
    if (p.name() == udp_message_size_property) {
      char* end = nullptr;
      udp_message_size = std::strtoul(p.value().c_str(), &end, 10);
      if (*end != '\0' || udp_message_size < 1400 || udp_message_size > 65500) {
        throw DdsError(settings_.profiles_file.string() + ": the security profile's " + udp_message_size_property +
                       " '" + p.value() + "' is not a number of bytes in [1400, 65500]");
      }
      continue;  // AMC's, not Fast DDS's
    }
    has_plugin = has_plugin || p.name() == "dds.sec.auth.plugin";
    qos.properties().properties().push_back(p);
  }
  raise_udp_message_size(qos, static_cast<std::uint32_t>(udp_message_size));
  if (!has_plugin) {
    throw DdsError(settings_.profiles_file.string() + ": the security profile '" + sec.profile +
                   "' selects no authentication plugin (property dds.sec.auth.plugin)");
  }
  const SecurityFiles files = security_files(sec.certs_dir, *identity);
  check_security_files(files, settings_.domain_id, std::time(nullptr));
  add_security_properties(qos.properties(), files);
  identity_ = std::string(to_string(*identity));
  permissions_ = files.permissions;
  log::debug("DDS Security: '", name, "' is identity ", identity_, " (", certificate_subject(files.certificate), ")");
}

std::string Participant::refused_because_of_permissions(std::string_view what) const {
  if (identity_.empty()) return {};
  return " (with DDS Security, identity '" + identity_ + "' needs its permissions, " + permissions_.string() +
         ", to allow it to " + std::string(what) + ")";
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
  if (!w) {
    throw DdsError("could not create a DDS writer on '" + topic->get_name() + "'" +
                   refused_because_of_permissions("write it"));
  }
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
  if (!r) {
    throw DdsError("could not create a DDS reader on '" + topic->get_name() + "'" +
                   refused_because_of_permissions("read it"));
  }
  return r;
}

void Participant::delete_writer(fdds::DataWriter* w) { publisher_->delete_datawriter(w); }

void Participant::delete_reader(fdds::DataReader* r) { subscriber_->delete_datareader(r); }

}  // namespace amc::dds
