#include "amc/monitor/discovery.hpp"

#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/reader/ReaderDiscoveryInfo.h>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>

#include <sstream>

namespace amc::monitor {

namespace rtps = eprosima::fastrtps::rtps;

std::string to_string(const rtps::GuidPrefix_t& prefix) {
  std::ostringstream s;
  s << prefix;
  return s.str();
}

std::string to_string(const rtps::GUID_t& guid) {
  std::ostringstream s;
  s << guid;
  return s.str();
}

void DiscoveryListener::on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                                 rtps::ParticipantDiscoveryInfo&& info) {
  using Status = rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
  const std::string prefix = to_string(info.info.m_guid.guidPrefix);
  std::lock_guard lock(mutex_);
  switch (info.status) {
    case Status::DISCOVERED_PARTICIPANT:
    case Status::CHANGED_QOS_PARTICIPANT:
      graph_.participant_found(prefix, info.info.m_participantName.to_string());
      break;
    case Status::REMOVED_PARTICIPANT:
    case Status::DROPPED_PARTICIPANT:
      graph_.participant_lost(prefix);
      break;
  }
}

void DiscoveryListener::on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                                rtps::ReaderDiscoveryInfo&& info) {
  using Status = rtps::ReaderDiscoveryInfo::DISCOVERY_STATUS;
  const auto& guid = info.info.guid();
  std::lock_guard lock(mutex_);
  if (info.status == Status::REMOVED_READER) {
    graph_.endpoint_lost(to_string(guid));
  } else {
    graph_.endpoint_found(to_string(guid), to_string(guid.guidPrefix), info.info.topicName().to_string(),
                          info.info.typeName().to_string(), false);
  }
}

void DiscoveryListener::on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                               rtps::WriterDiscoveryInfo&& info) {
  using Status = rtps::WriterDiscoveryInfo::DISCOVERY_STATUS;
  const auto& guid = info.info.guid();
  std::lock_guard lock(mutex_);
  if (info.status == Status::REMOVED_WRITER) {
    graph_.endpoint_lost(to_string(guid));
  } else {
    graph_.endpoint_found(to_string(guid), to_string(guid.guidPrefix), info.info.topicName().to_string(),
                          info.info.typeName().to_string(), true);
  }
}

void DiscoveryListener::exclude(const std::string& guid_prefix) {
  std::lock_guard lock(mutex_);
  excluded_ = guid_prefix;
}

TopicGraph DiscoveryListener::snapshot() const {
  std::lock_guard lock(mutex_);
  TopicGraph g = graph_;
  if (!excluded_.empty()) g.participant_lost(excluded_);
  return g;
}

}  // namespace amc::monitor
