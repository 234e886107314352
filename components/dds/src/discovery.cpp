#include "amc/dds/discovery.hpp"

#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/reader/ReaderDiscoveryInfo.h>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>

#include <sstream>

namespace amc::dds {

namespace {

namespace rtps = eprosima::fastrtps::rtps;

template <class Guid>
std::string text(const Guid& guid) {
  std::ostringstream s;
  s << guid;
  return s.str();
}

}  // namespace

void DiscoveryListener::on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                                 rtps::ParticipantDiscoveryInfo&& info) {
  using Status = rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
  const std::string prefix = text(info.info.m_guid.guidPrefix);
  switch (info.status) {
    case Status::DISCOVERED_PARTICIPANT:
    case Status::CHANGED_QOS_PARTICIPANT:
      sink_.participant_found(prefix, info.info.m_participantName.to_string());
      break;
    case Status::REMOVED_PARTICIPANT:
    case Status::DROPPED_PARTICIPANT:
      sink_.participant_lost(prefix);
      break;
  }
}

void DiscoveryListener::on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                                rtps::ReaderDiscoveryInfo&& info) {
  const auto& guid = info.info.guid();
  if (info.status == rtps::ReaderDiscoveryInfo::DISCOVERY_STATUS::REMOVED_READER) {
    sink_.endpoint_lost(text(guid));
  } else {
    sink_.endpoint_found(text(guid), text(guid.guidPrefix), info.info.topicName().to_string(),
                         info.info.typeName().to_string(), false);
  }
}

void DiscoveryListener::on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                               rtps::WriterDiscoveryInfo&& info) {
  const auto& guid = info.info.guid();
  if (info.status == rtps::WriterDiscoveryInfo::DISCOVERY_STATUS::REMOVED_WRITER) {
    sink_.endpoint_lost(text(guid));
  } else {
    sink_.endpoint_found(text(guid), text(guid.guidPrefix), info.info.topicName().to_string(),
                         info.info.typeName().to_string(), true);
  }
}

void DiscoveryListener::onParticipantAuthentication(eprosima::fastdds::dds::DomainParticipant*,
                                                    rtps::ParticipantAuthenticationInfo&& info) {
  sink_.participant_authenticated(text(info.guid.guidPrefix),
                                  info.status == rtps::ParticipantAuthenticationInfo::AUTHORIZED_PARTICIPANT);
}

}  // namespace amc::dds
