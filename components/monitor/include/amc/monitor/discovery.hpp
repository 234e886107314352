// Feeds a TopicGraph from DDS discovery: every participant, writer and
// reader on the domain, of any vendor. Pass it to the Participant as its
// listener; call exclude() with the participant's own GUID prefix.
#pragma once

#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include <mutex>
#include <string>

#include "amc/monitor/topic_graph.hpp"

namespace amc::monitor {

class DiscoveryListener : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
  void on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant*,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override;
  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;

  // Leaves this participant (our own) out of snapshot().
  void exclude(const std::string& guid_prefix);
  TopicGraph snapshot() const;

 private:
  mutable std::mutex mutex_;
  TopicGraph graph_;
  std::string excluded_;
};

// GUIDs as Fast DDS prints them ("1.f.2.3.4...|0.0.1.c1").
std::string to_string(const eprosima::fastrtps::rtps::GuidPrefix_t& prefix);
std::string to_string(const eprosima::fastrtps::rtps::GUID_t& guid);

}  // namespace amc::monitor
