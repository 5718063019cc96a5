// The one type support of every runtime reader and writer: it carries either a generated
// message object or a raw payload, so typed components and generic tools (recorder, CLI)
// share the participant. Internal to the runtime (dds.cpp).
#pragma once

#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstring>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace hubot::dds_detail {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps::rtps;

/// What a runtime reader or writer hands to the type support.
struct Envelope {
  const void* typed_in = nullptr;
  void* typed_out = nullptr;
  const std::span<const std::uint8_t>* raw_in = nullptr;
  std::vector<std::uint8_t>* raw_out = nullptr;
};

class EnvelopeType : public fdds::TopicDataType {
 public:
  EnvelopeType(const std::string& name, fdds::TopicDataType* generated) : generated_(generated) {
    setName(name.c_str());
    m_typeSize = generated_ ? generated_->m_typeSize : 4096;
    m_isGetKeyDefined = false;
  }
  ~EnvelopeType() override { delete generated_; }

  bool serialize(void* data, frtps::SerializedPayload_t* payload) override {
    auto* e = static_cast<Envelope*>(data);
    if (e->typed_in) {
      if (!generated_) return false;
      return generated_->serialize(const_cast<void*>(e->typed_in), payload);
    }
    if (!e->raw_in || e->raw_in->size() > payload->max_size) return false;
    std::memcpy(payload->data, e->raw_in->data(), e->raw_in->size());
    payload->length = static_cast<std::uint32_t>(e->raw_in->size());
    return true;
  }

  bool deserialize(frtps::SerializedPayload_t* payload, void* data) override {
    auto* e = static_cast<Envelope*>(data);
    if (e->typed_out) {
      if (!generated_) return false;
      try {
        return generated_->deserialize(payload, e->typed_out);
      } catch (...) {
        return false;  // a malformed payload from the network
      }
    }
    if (!e->raw_out) return false;
    e->raw_out->assign(payload->data, payload->data + payload->length);
    return true;
  }

  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    auto* e = static_cast<Envelope*>(data);
    // Sized now, so the returned function holds four bytes and never allocates.
    std::uint32_t n = 0;
    if (e->typed_in && generated_)
      n = generated_->getSerializedSizeProvider(const_cast<void*>(e->typed_in))();
    else if (e->raw_in)
      n = static_cast<std::uint32_t>(e->raw_in->size());
    return [n] { return n; };
  }

  void* createData() override { return new Envelope(); }
  void deleteData(void* data) override { delete static_cast<Envelope*>(data); }
  bool getKey(void*, frtps::InstanceHandle_t*, bool) override { return false; }

 private:
  fdds::TopicDataType* generated_;
};

}  // namespace hubot::dds_detail
