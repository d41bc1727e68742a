// ram_flash.cpp — RamFlashBase: NOR semantics, the power-cut injector and the
// device faults over a caller-owned image. Portable: no OS header, no heap,
// no exceptions; built for Cortex-M4F too.
#include <cstring>

#include "iwpgpe/port/detail/storage_bytes.hpp"
#include "iwpgpe/port/ram_flash.hpp"

namespace iwpgpe::port {

using detail::bump;

Status RamFlashBase::device_error() noexcept {
  bump(counters_.device_errors);
  return Status::kStorageError;
}

Status RamFlashBase::rejected(Status s) noexcept {
  bump(counters_.rejected_calls);
  return s;
}

std::uint8_t RamFlashBase::random_byte() noexcept {
  // A Weyl sequence through MurmurHash3's 32-bit finaliser: every seed,
  // small ones included, gives well-mixed bytes.
  rng_ += 0x9E3779B9U;
  std::uint32_t z = rng_;
  z = (z ^ (z >> 16U)) * 0x85EBCA6BU;
  z = (z ^ (z >> 13U)) * 0xC2B2AE35U;
  z ^= z >> 16U;
  return static_cast<std::uint8_t>(z >> 24U);
}

void RamFlashBase::cut() noexcept {
  powered_ = false;
  arm_ = Arm::kNone;
  bump(counters_.power_cuts);
}

void RamFlashBase::erase_all() noexcept { std::memset(image_, 0xFF, size_bytes()); }

void RamFlashBase::cut_power_after_programmed_bytes(std::size_t bytes, PowerCutDamage damage,
                                                    std::uint32_t seed) noexcept {
  arm_ = Arm::kProgrammedBytes;
  arm_count_ = bytes;
  damage_ = damage;
  rng_ = seed;
}

void RamFlashBase::cut_power_at_erase(std::size_t erases, PowerCutDamage damage, std::uint32_t seed) noexcept {
  arm_ = Arm::kErase;
  arm_count_ = erases;
  damage_ = damage;
  rng_ = seed;
}

void RamFlashBase::power_on() noexcept {
  powered_ = true;
  arm_ = Arm::kNone;
  op_ = Op::kNone;
  last_ = FlashPoll::kDone;
}

void RamFlashBase::cut_power_now(PowerCutDamage damage, std::uint32_t seed) noexcept {
  if (op_ == Op::kErase) {
    cut_power_at_erase(0, damage, seed);  // the erase meets the cut
  } else if (op_ == Op::kProgram) {
    // The share of its bytes the elapsed latency ticks stand for (no overflow).
    const std::size_t elapsed = op_latency_ - op_left_;
    const std::size_t latency = op_latency_;
    const std::size_t share = op_size_ / latency * elapsed + op_size_ % latency * elapsed / latency;
    cut_power_after_programmed_bytes(share, damage, seed);  // the program meets the cut after `share` bytes
  }
  if (op_ != Op::kNone) { complete(); }
  disarm_power_cut();
  if (powered_) { cut(); }  // no operation, or one that failed before reaching the cut
}

Status RamFlashBase::start_erase_sector(std::size_t sector) noexcept {
  if (op_ != Op::kNone) { return rejected(Status::kInvalidConfig); }
  if (!powered_) { return device_error(); }
  if (sector >= sector_count_) { return rejected(Status::kOutOfRange); }
  op_ = Op::kErase;
  op_at_ = sector;
  op_latency_ = erase_latency_;
  op_left_ = erase_latency_;
  if (op_left_ == 0U) { complete(); }
  return Status::kOk;
}

Status RamFlashBase::start_program_bytes(std::size_t offset, const std::uint8_t* data, std::size_t size) noexcept {
  if (op_ != Op::kNone) { return rejected(Status::kInvalidConfig); }
  if (!powered_) { return device_error(); }
  if (data == nullptr && size > 0U) { return rejected(Status::kInvalidConfig); }
  if (offset % unit_ != 0U || size % unit_ != 0U) { return rejected(Status::kInvalidConfig); }
  if (offset > size_bytes() || size > size_bytes() - offset) { return rejected(Status::kOutOfRange); }
  op_ = Op::kProgram;
  op_at_ = offset;
  op_data_ = data;
  op_size_ = size;
  op_latency_ = program_latency_;
  op_left_ = program_latency_;
  if (op_left_ == 0U) { complete(); }
  return Status::kOk;
}

void RamFlashBase::complete() noexcept {
  const Op op = op_;
  op_ = Op::kNone;
  const Status st = op == Op::kErase ? erase_sector(op_at_) : program_bytes(op_at_, op_data_, op_size_);
  last_ = st == Status::kOk ? FlashPoll::kDone : FlashPoll::kFailed;
}

FlashPoll RamFlashBase::poll_operation() noexcept {
  if (op_ == Op::kNone) { return last_; }
  if (--op_left_ > 0U) {
    bump(counters_.busy_polls);
    return FlashPoll::kBusy;
  }
  complete();
  return last_;
}

void RamFlashBase::clear_faults() noexcept {
  fail_erase_sector_ = kNoFault;
  fail_program_offset_ = kNoFault;
  stuck_offset_ = kNoFault;
  stuck_mask_ = 0;
}

Status RamFlashBase::erase_sector(std::size_t sector) noexcept {
  if (!powered_) { return device_error(); }
  if (sector >= sector_count_) { return rejected(Status::kOutOfRange); }
  if (sector == fail_erase_sector_) { return device_error(); }
  std::uint8_t* const s = image_ + sector * sector_bytes_;
  if (arm_ == Arm::kErase) {
    if (arm_count_ == 0U) {
      if (damage_ == PowerCutDamage::kPartial) {
        for (std::size_t i = 0; i < sector_bytes_; ++i) { s[i] = static_cast<std::uint8_t>(s[i] | random_byte()); }
      }
      cut();
      return device_error();
    }
    --arm_count_;
  }
  std::memset(s, 0xFF, sector_bytes_);
  bump(counters_.erases);
  return Status::kOk;
}

Status RamFlashBase::program_bytes(std::size_t offset, const std::uint8_t* data, std::size_t size) noexcept {
  if (!powered_) { return device_error(); }
  if (data == nullptr && size > 0U) { return rejected(Status::kInvalidConfig); }
  if (offset % unit_ != 0U || size % unit_ != 0U) { return rejected(Status::kInvalidConfig); }
  if (offset > size_bytes() || size > size_bytes() - offset) { return rejected(Status::kOutOfRange); }
  std::uint8_t* const d = image_ + offset;
  if (require_erased_) {
    for (std::size_t i = 0; i < size; ++i) {
      if (d[i] != 0xFFU) { return device_error(); }
    }
  }
  // Where the call stops early: an injected program fault or the power cut.
  std::size_t n = size;
  bool fault = false;
  bool power_cut = false;
  if (fail_program_offset_ >= offset && fail_program_offset_ - offset < size) {
    n = fail_program_offset_ - offset;
    fault = true;
  }
  if (arm_ == Arm::kProgrammedBytes && arm_count_ < n) {
    n = arm_count_;
    fault = false;
    power_cut = true;
  }
  for (std::size_t i = 0; i < n; ++i) {
    std::uint8_t keep = 0;  // bits that stay 1 whatever is programmed
    if (offset + i == stuck_offset_) { keep = stuck_mask_; }
    d[i] = static_cast<std::uint8_t>(d[i] & (data[i] | keep));
  }
  counters_.bytes_programmed = counters_.bytes_programmed > UINT32_MAX - n
                                   ? UINT32_MAX
                                   : static_cast<std::uint32_t>(counters_.bytes_programmed + n);
  if (power_cut) {
    if (damage_ == PowerCutDamage::kPartial) {
      // A random subset of the bits that programming would have cleared.
      const auto clearing = static_cast<std::uint8_t>(d[n] & static_cast<std::uint8_t>(~data[n]));
      d[n] = static_cast<std::uint8_t>(d[n] & static_cast<std::uint8_t>(~(clearing & random_byte())));
    }
    cut();
    return device_error();
  }
  if (arm_ == Arm::kProgrammedBytes) { arm_count_ -= n; }
  if (fault) { return device_error(); }
  bump(counters_.programs);
  return Status::kOk;
}

Status RamFlashBase::read_bytes(std::size_t offset, std::uint8_t* out, std::size_t size) noexcept {
  if (!powered_) { return device_error(); }
  if (op_ != Op::kNone) { return rejected(Status::kInvalidConfig); }
  if (out == nullptr && size > 0U) { return rejected(Status::kInvalidConfig); }
  if (offset > size_bytes() || size > size_bytes() - offset) { return rejected(Status::kOutOfRange); }
  if (size > 0U) { std::memcpy(out, image_ + offset, size); }
  bump(counters_.reads);
  return Status::kOk;
}

}  // namespace iwpgpe::port
