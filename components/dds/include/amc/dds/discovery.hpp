// DDS discovery as plain events: every participant, writer and reader on the
// domain, of any vendor, with identities as the GUID strings Fast DDS prints
// ("1.f.2.3.4...|0.0.1.c1"). Pass the DiscoveryListener to the Participant;
// the sink's calls come on a DDS thread, one at a time.
#pragma once

#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include <string>

namespace amc::dds {

class DiscoverySink {
 public:
  virtual ~DiscoverySink() = default;
  virtual void participant_found(const std::string& guid_prefix, const std::string& name) = 0;
  virtual void participant_lost(const std::string& guid_prefix) = 0;
  // guid: the endpoint's full GUID; guid_prefix: its participant's.
  virtual void endpoint_found(const std::string& guid, const std::string& guid_prefix, const std::string& topic,
                              const std::string& type, bool writer) = 0;
  virtual void endpoint_lost(const std::string& guid) = 0;
  // With DDS Security: the handshake with that participant ended, with
  // authentication (and permission to join) or without.
  virtual void participant_authenticated(const std::string& guid_prefix, bool authorized) {
    (void)guid_prefix, (void)authorized;
  }
};

class DiscoveryListener : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  explicit DiscoveryListener(DiscoverySink& sink) : sink_(sink) {}
  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
  void on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant*,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override;
  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;
  void onParticipantAuthentication(eprosima::fastdds::dds::DomainParticipant*,
                                   eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override;

 private:
  DiscoverySink& sink_;
};

}  // namespace amc::dds
