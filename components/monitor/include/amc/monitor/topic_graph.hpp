// What DDS discovery shows of a domain: the participants (name, GUID
// prefix) and, per topic, its type and how many writers and readers it has.
// Fed by the shell's DomainParticipantListener (any vendor's participants
// and topics, AMC's or not); identities are the GUIDs as strings.
#pragma once

#include <cstddef>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace amc::monitor {

class TopicGraph {
 public:
  struct Participant {
    std::string name;
    std::string guid_prefix;
    // With DDS Security: "authenticated" or "refused at authentication"
    // (this participant's handshake with it); empty when none ended.
    std::string authentication;
  };
  struct Topic {
    std::string name;
    std::set<std::string> types;  // more than one: writers and readers disagree
    std::size_t writers = 0;
    std::size_t readers = 0;
  };

  void participant_found(const std::string& guid_prefix, const std::string& name);
  // Forgets the participant and every endpoint it had.
  void participant_lost(const std::string& guid_prefix);
  // guid: the endpoint's full GUID; its participant is the first 12 bytes (guid_prefix).
  void endpoint_found(const std::string& guid, const std::string& guid_prefix, const std::string& topic,
                      const std::string& type, bool writer);
  void endpoint_lost(const std::string& guid);
  void participant_authenticated(const std::string& guid_prefix, bool authorized);

  std::vector<Participant> participants() const;  // by name, then prefix
  std::vector<Topic> topics() const;              // by name
  // The listing `amc-monitor list` prints, or one JSON object.
  std::string text() const;
  std::string json() const;

 private:
  struct Endpoint {
    std::string participant, topic, type;
    bool writer = false;
  };
  std::map<std::string, std::string> participants_;  // prefix -> name
  std::map<std::string, Endpoint> endpoints_;        // guid -> endpoint
  std::map<std::string, bool> authorized_;           // prefix -> the handshake's outcome
};

}  // namespace amc::monitor
