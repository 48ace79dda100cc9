// PublisherImpl::publish and its DDS write, defined after SubscriptionImpl: the intra-process
// hand-over delivers into the local subscriptions.
#pragma once

#include "subscription_impl.hpp"

namespace omni::core::detail {

template <class T>
void PublisherImpl<T>::publish(const T& msg, bool end_of_run) {
  // No lock is held during the intra-process hand-over: releasing the last
  // reference to a subscription destroys it, which takes entity_mutex.
  if (detached_.load()) return;  // Context (or this publisher) torn down
  published_.fetch_add(1, std::memory_order_relaxed);
  counters_->published.fetch_add(1, std::memory_order_relaxed);
  note_publish_time();
  if (core_->intra_process) {
    // An on-demand writer being created (it matched, its constructor has not returned):
    // wait for it, so that this sample carries the writer's identity on both paths.
    if (lazy_.load(std::memory_order_acquire) && remote_readers_.load() > 0) std::lock_guard<std::mutex> wl(write_mutex_);
    auto subs = core_->local_subscriptions(topic_);
    if (subs && !subs->empty()) {
      // Copied into each local subscription's ring (no allocation per message).
      MessageInfo info;
      info.source_timestamp_ns = now_ns();
      info.reception_timestamp_ns = info.source_timestamp_ns;
      info.intra_process = true;
      info.publisher_id = id_.load(std::memory_order_relaxed);
      info.publisher_gid = identity_gid();
      info.end_of_run = end_of_run;
      if (has_token_.load(std::memory_order_acquire)) info.sender_token = token_;
      for (const auto& weak : *subs) {
        if (auto sub = weak.lock()) static_cast<SubscriptionImpl<T>*>(sub.get())->enqueue(msg, info);
      }
    }
    // Skip DDS (and its serialisation) when nobody outside this participant
    // listens. This is safe for VOLATILE topics: a reader that matches later
    // would not receive earlier samples anyway, and remote_readers_ is
    // updated on match, so it gets every sample published after that.
    // TRANSIENT_LOCAL must keep its history for late joiners: always write.
    if (remote_readers_.load() == 0 && qos_.durability == QosProfile::Durability::Volatile) {
      counters_->intra_only.fetch_add(1, std::memory_order_relaxed);
      return;
    }
  }
  std::lock_guard<std::mutex> wl(write_mutex_);
  if (writer_ != nullptr) write_locked(msg, end_of_run);
}

template <class T>
void PublisherImpl<T>::write_locked(const T& msg, bool end_of_run) {
  // The end-of-run marker: the related sample identity (inline QoS), only on that sample.
  rtps::WriteParams params;
  if (end_of_run) {
    rtps::SampleIdentity marker;
    marker.writer_guid(writer_->guid());
    marker.sequence_number(rtps::SequenceNumber_t(kEndOfRunMarkerHigh, 0u));
    params.related_sample_identity(marker);
  } else if (has_token_.load(std::memory_order_relaxed)) {
    rtps::SampleIdentity token;
    rtps::GUID_t g;
    std::memcpy(g.guidPrefix.value, token_.data(), 12);
    std::memcpy(g.entityId.value, token_.data() + 12, 4);
    token.writer_guid(g);
    token.sequence_number(rtps::SequenceNumber_t(kSenderTokenHigh, 0u));
    params.related_sample_identity(token);
  }
  const bool with_params = end_of_run || has_token_.load(std::memory_order_relaxed);
  if (loans_) {
    // Zero copy: borrow the sample from the writer's payload pool (shared
    // memory when data sharing is on), put the message bytes there (for a
    // plain type this memcpy is the whole serialisation) and write the loan.
    void* sample = nullptr;
    if (writer_->loan_sample(sample, dds::DataWriter::LoanInitializationKind::NO_LOAN_INITIALIZATION) ==
        ReturnCode_t::RETCODE_OK) {
      const PlainLayout& layout = plain_layout<T, typename PubSubTypeOf<T>::type>();
      auto* bytes = static_cast<unsigned char*>(sample);
      std::memcpy(bytes, &msg, layout.cdr_size);
      for (uint16_t pad : layout.padding) bytes[pad] = 0;
      if (layout.loan_size > layout.cdr_size) std::memset(bytes + layout.cdr_size, 0, layout.loan_size - layout.cdr_size);
      // The encapsulation header in front of the sample: Fast DDS sets byte 1
      // (CDR_LE); the others are whatever the pooled buffer held. Identifier
      // high byte and options must be 0 (XCDR1, no padding announced).
      unsigned char* header = bytes - rtps::SerializedPayload_t::representation_header_size;
      header[0] = 0x00;
      header[2] = 0x00;
      header[3] = 0x00;
      const bool written = with_params ? writer_->write(sample, params)
                                      : writer_->write(sample, rtps::c_InstanceHandle_Unknown) == ReturnCode_t::RETCODE_OK;
      if (written) {
        loaned_.fetch_add(1, std::memory_order_relaxed);
        counters_->dds_loaned.fetch_add(1, std::memory_order_relaxed);
        g_loaned_writes.fetch_add(1, std::memory_order_relaxed);
      } else {
        // A failed write (history full past max_blocking_time) gives the loan back to us.
        writer_->discard_loan(sample);
      }
      return;
    }
    // Pool exhausted (cannot happen with KEEP_LAST, but be safe): the copying path.
  }
  if (with_params) writer_->write(const_cast<T*>(&msg), params);
  else writer_->write(const_cast<T*>(&msg));
  counters_->dds_serialized.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace omni::core::detail
