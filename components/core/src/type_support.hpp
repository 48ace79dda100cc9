// The type support of the wire types: the plain-layout check (a type whose memory is its CDR
// encoding is written from a loaned sample) and fastddsgen's TopicDataType wrapped to count
// (de)serialisations.
#pragma once

#include "counters.hpp"
#include "wire_bounds.hpp"

namespace omni::core::detail {

// Fast DDS calls a type "plain" when its in-memory representation is its CDR
// encoding; then DataWriter::loan_sample() hands out the sample's bytes inside
// a payload (after the 4-byte encapsulation header) and writing the loan needs
// no serialisation, and a data-sharing reader in another process reads those
// bytes from shared memory. fastddsgen 2.3 generates `is_plain() { return
// true; }` for every struct without strings or sequences, without checking
// the layout. PlainLayout checks it for this machine and compiler: the
// members must sit at their CDR offsets (XCDR1, little endian: alignment =
// size, relative to the end of the encapsulation header), and the loaned
// region must hold them.
//
// The check: deserialize a payload of all-0xFF bytes into a zero-filled
// object, so every member byte becomes 0xFF and every padding byte stays 0;
// serialize that object into a zero-filled payload, so CDR member bytes are
// 0xFF and CDR alignment gaps 0. The type is plain iff both byte maps agree
// over the CDR size and the object has nothing but padding after it. The map
// also gives the padding bytes, which the loan path zeroes (deterministic
// wire bytes, no stray stack contents).
struct PlainLayout {
  bool plain = false;
  size_t cdr_size = 0;                 // bytes of the members in CDR = in memory (from offset 0)
  size_t loan_size = 0;                // bytes available in a loaned sample (m_typeSize - header)
  std::vector<uint16_t> padding;       // padding byte offsets inside [0, cdr_size)
  std::string why_not;                 // empty when plain
};

template <class T, class GeneratedPubSubType>
PlainLayout check_plain_layout() {
  static_assert(sizeof(T) < 65536, "wire types are small");
  PlainLayout out;
  GeneratedPubSubType type;
#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
  out.why_not = "big-endian host: memory layout is not the little-endian CDR a loan declares";
  return out;
#endif
#ifdef TOPIC_DATA_TYPE_API_HAS_IS_PLAIN
  if (!type.is_plain()) {
    out.why_not = "the generated TopicDataType is not plain";
    return out;
  }
#endif
  constexpr uint32_t kHeader = rtps::SerializedPayload_t::representation_header_size;
  if (type.m_typeSize < kHeader) {
    out.why_not = "no room for the encapsulation header";
    return out;
  }
  out.loan_size = type.m_typeSize - kHeader;

  alignas(T) unsigned char object_bytes[sizeof(T)];
  std::memset(object_bytes, 0, sizeof object_bytes);
  T* object = new (object_bytes) T();
  std::memset(object_bytes, 0, sizeof object_bytes);  // constructors may leave padding alone: zero it all
  rtps::SerializedPayload_t ones(type.m_typeSize);
  std::memset(ones.data, 0xFF, type.m_typeSize);
  ones.data[0] = 0x00;
  ones.data[1] = 0x01;  // CDR_LE
  ones.data[2] = ones.data[3] = 0x00;
  ones.length = type.m_typeSize;
  bool ok = false;
  try {
    ok = type.deserialize(&ones, object);
  } catch (const std::exception&) {
    ok = false;
  }
  rtps::SerializedPayload_t cdr(type.m_typeSize);
  std::memset(cdr.data, 0, type.m_typeSize);
  if (ok) ok = type.serialize(object, &cdr);
  if (!ok || cdr.length < kHeader) {
    object->~T();
    out.why_not = "cannot round-trip a sample";
    return out;
  }
  out.cdr_size = cdr.length - kHeader;
  if (out.cdr_size > out.loan_size) {
    out.why_not = "members do not fit the loaned sample";
  } else if (out.cdr_size > sizeof(T)) {
    out.why_not = "CDR encoding is longer than the object";
  } else {
    for (size_t i = 0; i < sizeof(T) && out.why_not.empty(); ++i) {
      const unsigned char mem = object_bytes[i];
      const unsigned char wire = i < out.cdr_size ? cdr.data[kHeader + i] : 0x00;
      if (mem != wire || (mem != 0x00 && mem != 0xFF)) {
        out.why_not = "member byte " + std::to_string(i) + " is not at its CDR offset";
      } else if (i < out.cdr_size && mem == 0x00) {
        out.padding.push_back(static_cast<uint16_t>(i));
      }
    }
  }
  object->~T();
  out.plain = out.why_not.empty();
  return out;
}

template <class T, class GeneratedPubSubType>
const PlainLayout& plain_layout() {
  static const PlainLayout layout = check_plain_layout<T, GeneratedPubSubType>();
  return layout;
}

// An owned read of a plain type in progress on this thread (SubscriptionImpl::deliver_batches
// with intra-process delivery): its batch buffers and the participant's own GUID prefix.
// Fast DDS 2.9 fills a sample's SampleInfo before it decodes the sample into its slot
// (ReadTakeCommand::add_sample: generate_info, then deserialize_sample), so the decoder can
// tell a sample of our own participant, which was handed on intra-process already and is
// never used from DDS, and leave it undecoded (the batch's infos start without a writer, so
// an order other than 2.9's only costs the decode).
struct OwnedRead {
  void* const* slots = nullptr;  // the batch's elements
  const dds::SampleInfoSeq* infos = nullptr;
  int n = 0;
  rtps::GuidPrefix_t own;
  bool own_sample(const void* data) const {
    for (int i = 0; i < n && i < infos->length(); ++i)
      if (slots[i] == data) return (*infos)[i].sample_identity.writer_guid().guidPrefix == own;
    return false;
  }
};
inline const OwnedRead*& current_owned_read() {
  static thread_local const OwnedRead* read = nullptr;
  return read;
}

// Wraps a fastddsgen TopicDataType and counts (de)serialisations, so tests
// can tell a DDS hop from an intra-process hand-over, and declares
// plainness from the checked layout (see PlainLayout) instead of trusting the
// generator. Type name, size and bounded flag are the generated ones, so the
// wire is unchanged.
template <class T, class GeneratedPubSubType>
class CountingPubSubType : public GeneratedPubSubType {
 public:
  bool serialize(void* data, rtps::SerializedPayload_t* payload) override {
    g_serialize_calls.fetch_add(1, std::memory_order_relaxed);
    return GeneratedPubSubType::serialize(data, payload);
  }
  // Every sample from another participant is decoded here (SubscriptionImpl reads into
  // buffers of its own, never loans, so a plain type is decoded too) and refused, false, if
  // it is malformed: an encapsulation other than plain CDR (big or little endian), fewer
  // bytes than its members (fastcdr), more than its members and the alignment padding of the
  // last 4-byte word, a value fastcdr rejects (a boolean byte other than 0, 1), or a value
  // outside the type's documented bounds (wire_bounds.hpp). Fast DDS then removes the sample
  // from the reader's history; the refusal is counted in thread_malformed_samples() for the
  // subscription that is reading (SubscriptionImpl::on_data_available). No exception leaves:
  // fastcdr's would unwind through Fast DDS's receive thread.
  bool deserialize(rtps::SerializedPayload_t* payload, void* data) override {
    if (const OwnedRead* r = current_owned_read(); r != nullptr && r->own_sample(data)) return true;  // never handed on
    g_deserialize_calls.fetch_add(1, std::memory_order_relaxed);
    if (decode(payload, data)) return true;
    ++thread_malformed_samples();
    return false;
  }
#ifdef TOPIC_DATA_TYPE_API_HAS_IS_PLAIN
  bool is_plain() const override { return plain_layout<T, GeneratedPubSubType>().plain; }
#endif

 private:
  bool decode(rtps::SerializedPayload_t* payload, void* data) {
    constexpr uint32_t kHeader = rtps::SerializedPayload_t::representation_header_size;
    if (payload == nullptr || payload->data == nullptr || payload->length < kHeader) return false;
    if (payload->data[0] != 0x00 || payload->data[1] > 0x01) return false;  // CDR_BE, CDR_LE
    try {
      if (!GeneratedPubSubType::deserialize(payload, data)) return false;
    } catch (...) {
      return false;
    }
    T& msg = *static_cast<T*>(data);
    const PlainLayout& layout = plain_layout<T, GeneratedPubSubType>();
    const uint32_t members = layout.plain ? static_cast<uint32_t>(layout.cdr_size)
                                          : static_cast<uint32_t>(T::getCdrSerializedSize(msg));
    if (payload->length - kHeader > members + 3) return false;
    return within_documented_bounds(msg);
  }
};

// Maps a message struct to its generated TopicDataType; specialised for
// every entry of OMNI_CORE_MESSAGE_TYPES in message_types.cpp.
template <class T>
struct PubSubTypeOf;

}  // namespace omni::core::detail
