// Which generated TopicDataType serializes which generated message type.
#pragma once

#include <cstdint>
#include <span>

#include <fastdds/rtps/common/SerializedPayload.h>

#include <amc/msg/commonPubSubTypes.h>
#include <amc/msg/estimatorPubSubTypes.h>
#include <amc/msg/mpcPubSubTypes.h>
#include <amc/msg/robotPubSubTypes.h>
#include <amc/msg/statusPubSubTypes.h>
#include <amc/msg/supervisorPubSubTypes.h>

namespace amc::dds {

template <class T>
struct TypeSupportOf;  // specialised below for every message of idl/

#define AMC_DDS_TYPE(Msg)                       \
  template <>                                   \
  struct TypeSupportOf<amc::msg::Msg> {         \
    using type = amc::msg::Msg##PubSubType;     \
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

// Registers the TypeObjects of every AMC type (for type-aware tools such as
// amc-monitor and foreign DDS participants). Idempotent.
void register_type_objects();

}  // namespace amc::dds
