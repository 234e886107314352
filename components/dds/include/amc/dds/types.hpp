// Which generated TopicDataType serializes which generated message type,
// and the CDR bytes of a message both ways.
#pragma once

#include <cstdint>
#include <cstring>
#include <span>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>
#include <fastdds/rtps/common/SerializedPayload.h>

#include <amc/msg/commonPubSubTypes.h>
#include <amc/msg/estimatorPubSubTypes.h>
#include <amc/msg/mpcPubSubTypes.h>
#include <amc/msg/robotPubSubTypes.h>
#include <amc/msg/statusPubSubTypes.h>
#include <amc/msg/supervisorPubSubTypes.h>

namespace amc::dds {

// A generated type whose deserialize cannot throw. Fast CDR throws
// BadParamException for bytes that are no CDR of the type (an encapsulation
// that is not CDR, a boolean neither 0 nor 1), and the generated code
// catches only NotEnoughMemoryException: inside a DataReader's take, one
// such sample from the network would end the process. It is dropped
// (false), as a sample too short for its type is.
template <class PubSubType>
class CheckedPubSubType : public PubSubType {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return PubSubType::deserialize(payload, data);
    } catch (const eprosima::fastcdr::exception::Exception&) {
      return false;
    }
  }
};

// fastddsgen 2.3's code for a sequence<string> resizes to the count it reads
// before it reads any element: a ModelEstimate claiming 2^32 names makes the
// reader allocate 256 GB. The count is read first, with
// the generated code for what precedes it, and one beyond the IDL's bound
// drops the sample.
template <>
inline bool CheckedPubSubType<msg::ModelEstimatePubSubType>::deserialize(
    eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) {
  try {
    eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(payload->data), payload->length);
    eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
    cdr.read_encapsulation();
    msg::MessageHeader header;
    header.deserialize(cdr);
    std::uint64_t version = 0;
    std::uint32_t names = 0;
    cdr >> version >> names;
    if (names > msg::MAX_ESTIMATED_PARAMETERS) return false;
    return msg::ModelEstimatePubSubType::deserialize(payload, data);
  } catch (const eprosima::fastcdr::exception::Exception&) {
    return false;
  }
}

template <class T>
struct TypeSupportOf;  // specialised below for every message of idl/

#define AMC_DDS_TYPE(Msg)                                       \
  template <>                                                   \
  struct TypeSupportOf<amc::msg::Msg> {                         \
    using type = CheckedPubSubType<amc::msg::Msg##PubSubType>;  \
  };
AMC_DDS_TYPE(State)
AMC_DDS_TYPE(AppliedInput)
AMC_DDS_TYPE(Push)
AMC_DDS_TYPE(MpcSettings)
AMC_DDS_TYPE(MpcStatus)
AMC_DDS_TYPE(GainSchedule)
AMC_DDS_TYPE(ModeCommand)
AMC_DDS_TYPE(TaskCommand)
AMC_DDS_TYPE(TaskResult)
AMC_DDS_TYPE(ComponentStatus)
AMC_DDS_TYPE(RtLoopStatus)
AMC_DDS_TYPE(ScheduleLinkStatus)
AMC_DDS_TYPE(ModelEstimate)
#undef AMC_DDS_TYPE

// A message as the CDR bytes DDS puts on the wire (encapsulation header
// included), through its generated type: for taps that hand on what they
// received and for recordings made without DDS (amc-experiment's MCAP file).
// Reuses its buffer; the bytes are valid until the next call.
template <class T>
class CdrSerializer {
 public:
  // Empty if the type refused (only for a message beyond its IDL bounds).
  std::span<const std::uint8_t> operator()(const T& m) {
    const std::uint32_t size = type_.getSerializedSizeProvider(const_cast<T*>(&m))();
    if (payload_.max_size < size) payload_.reserve(size);
    payload_.length = 0;
    payload_.pos = 0;
    if (!type_.serialize(const_cast<T*>(&m), &payload_)) return {};
    return {payload_.data, payload_.length};
  }
  // The DDS type's name: "amc::msg::State".
  const char* type_name() const { return type_.getName(); }

 private:
  typename TypeSupportOf<T>::type type_;
  eprosima::fastrtps::rtps::SerializedPayload_t payload_;
};

// A message from CDR bytes as DDS received them, through its generated
// type: false when the bytes are not one (too short, a sequence longer than
// the bytes, an encapsulation that is not CDR). Reuses its buffer.
template <class T>
class CdrDeserializer {
 public:
  bool operator()(std::span<const std::uint8_t> cdr, T& out) {
    if (cdr.empty()) return false;
    const auto size = static_cast<std::uint32_t>(cdr.size());
    if (payload_.max_size < size) payload_.reserve(size);
    std::memcpy(payload_.data, cdr.data(), cdr.size());
    payload_.length = size;
    payload_.pos = 0;
    return type_.deserialize(&payload_, &out);
  }

 private:
  typename TypeSupportOf<T>::type type_;
  eprosima::fastrtps::rtps::SerializedPayload_t payload_;
};

// Registers the TypeObjects of every AMC type (for type-aware tools such as
// amc-monitor and foreign DDS participants). Idempotent.
void register_type_objects();

}  // namespace amc::dds
