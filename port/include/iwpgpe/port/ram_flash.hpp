// iwpgpe/port/ram_flash.hpp — a NOR flash in RAM, with a power-cut injector
// and device faults: the flash of the tests, of the host simulation and of a
// microcontroller build without a real flash driver.
//
// NorFlash semantics exactly (nor_flash.hpp): erase sets a sector to 0xFF,
// program ANDs (or, with set_require_erased(true), refuses a unit that is
// not erased, like flashes with ECC), offsets and sizes of program() must be
// multiples of the program unit.
//
// Power cut: cut_power_after_programmed_bytes(K) lets K more bytes be
// programmed normally; the program() call that reaches byte K + 1 programs
// the bytes before it, damages byte K + 1 as the PowerCutDamage says, and
// the device is off: that call and every erase / program / read after it
// return kStorageError and change nothing, until power_on() (the reboot).
// cut_power_at_erase(n) does the same to the (n+1)-th erase from now. Both
// count from the moment they are armed. cut_power_now() cuts at once, in the
// middle of the operation that is running (if any).
//
// Latency: set_latency_polls(erase, program) makes an erase / a program
// take that many poll() calls (a poll per control tick: latency in ticks);
// the operation's effect (and a power cut armed inside it) lands at the
// last of them. 0 (the default) is the synchronous device: the operation
// ends inside start_erase() / start_program().
//
// Portable (no OS header), heap-free, no exceptions; the logic is in
// src/ram_flash.cpp (archive iwpgpe::port), the image in RamFlash<…>.
#pragma once

#include <cstddef>
#include <cstdint>

#include "iwpgpe/port/nor_flash.hpp"
#include "iwpgpe/status.hpp"

namespace iwpgpe::port {

/// What the power cut leaves of the operation it interrupts.
enum class PowerCutDamage : std::uint8_t {
  /// Program: the interrupted byte keeps its old value. Erase: the sector is
  /// untouched.
  kNone = 0,
  /// Program: the interrupted byte gets a random subset of the 0-bits it was
  /// being programmed with (partially written garbage). Erase: every byte of
  /// the sector gets a random subset of the 1-bits the erase would have set.
  kPartial,
};

/// Counters of a RamFlash. Only go up (saturating).
struct RamFlashCounters {
  std::uint32_t erases = 0;            ///< completed erases
  std::uint32_t programs = 0;          ///< completed program() calls
  std::uint32_t bytes_programmed = 0;  ///< bytes of completed and interrupted program() calls
  std::uint32_t reads = 0;             ///< completed read() calls
  std::uint32_t power_cuts = 0;        ///< operations a power cut interrupted
  std::uint32_t device_errors = 0;     ///< calls answered kStorageError (injected faults, power off)
  std::uint32_t rejected_calls = 0;    ///< calls answered kInvalidConfig / kOutOfRange
  std::uint32_t busy_polls = 0;        ///< poll() calls answered kBusy (latency ticks waited)
};

class RamFlashBase : public NorFlash {
 public:
  std::size_t sector_bytes() const noexcept override { return sector_bytes_; }
  std::size_t sector_count() const noexcept override { return sector_count_; }
  std::size_t program_unit_bytes() const noexcept override { return unit_; }
  /// NorFlash::start_erase. Also refuses (kStorageError) while the power is
  /// off; the erase fails (poll(): kFailed) on the sector given to
  /// fail_erase() or at an armed power cut. Cost: O(1), plus the O(sector_bytes)
  /// memset at the poll() that ends it (inside this call with latency 0).
  Status start_erase(std::size_t sector) noexcept override { return start_erase_sector(sector); }
  /// NorFlash::start_program. Also refuses (kStorageError) while the power is
  /// off. Programming fails (poll(): kFailed) at the byte given to
  /// fail_program_at() (the bytes before it in the call are programmed),
  /// when a power cut falls in the call, and with set_require_erased(true)
  /// on a range that is not all 0xFF (nothing programmed). Bits given to
  /// stick_bits_at_one() stay 1 silently (kDone). Cost: O(1), plus O(size)
  /// at the poll() that ends it (inside this call with latency 0).
  Status start_program(std::size_t offset, const std::uint8_t* data, std::size_t size) noexcept override {
    return start_program_bytes(offset, data, size);
  }
  /// NorFlash::poll: counts one latency tick of the running operation; the
  /// last one applies it. Cost: O(1), or the operation's cost at its end.
  FlashPoll poll() noexcept override { return poll_operation(); }
  /// NorFlash::read. Also fails (kStorageError) while the power is off, and
  /// (kInvalidConfig) while an operation is running (a NOR array cannot be
  /// read while it is programmed or erased). Cost: O(size) memcpy.
  Status read(std::size_t offset, std::uint8_t* out, std::size_t size) noexcept override {
    return read_bytes(offset, out, size);
  }

  /// Bytes in the device. Cannot fail. O(1).
  std::size_t size_bytes() const noexcept { return sector_bytes_ * sector_count_; }
  /// The image itself, size_bytes() long: for snapshots (memcpy out and back
  /// in), planted corruption and inspection. Bypasses power, faults and
  /// counters. Cannot fail. O(1).
  std::uint8_t* data() noexcept { return image_; }
  const std::uint8_t* data() const noexcept { return image_; }
  /// Sets the whole image to 0xFF (a factory-fresh part); counters, power
  /// and faults unchanged. Cannot fail. O(size_bytes()).
  void erase_all() noexcept;

  /// Arms the power cut after `bytes` more programmed bytes (0 = the very
  /// next programmed byte is the interrupted one). Replaces any armed cut.
  /// `seed` drives kPartial's random bits. Cannot fail. O(1).
  void cut_power_after_programmed_bytes(std::size_t bytes, PowerCutDamage damage, std::uint32_t seed = 1) noexcept;
  /// Arms the power cut at the erase after `erases` more completed erases
  /// (0 = the next erase). Replaces any armed cut. Cannot fail. O(1).
  void cut_power_at_erase(std::size_t erases, PowerCutDamage damage, std::uint32_t seed = 1) noexcept;
  /// Cuts the power now. An operation that is running is interrupted: an
  /// erase as by cut_power_at_erase(0, damage); a program after the share of
  /// its bytes its elapsed latency ticks stand for (floor(size * elapsed /
  /// latency)), the next byte damaged as `damage` says. With no operation
  /// running only the power goes (the image is untouched). Cannot fail.
  /// O(size of the running operation).
  void cut_power_now(PowerCutDamage damage, std::uint32_t seed = 1) noexcept;
  /// Disarms an armed power cut (the power stays as it is). Cannot fail. O(1).
  void disarm_power_cut() noexcept { arm_ = Arm::kNone; }
  /// False from a power cut until power_on(). Cannot fail. O(1).
  bool powered() const noexcept { return powered_; }
  /// The reboot: power back on, any armed cut disarmed, no operation
  /// running (poll(): kDone); the image, faults, latency and counters stay.
  /// Cannot fail. O(1).
  void power_on() noexcept;

  /// Latency in poll() calls: an erase ends at the erase_polls-th poll()
  /// after its start, a program at the program_polls-th (whatever its size);
  /// 0 = inside the start call (the synchronous device, the default). The
  /// synchronous erase() / program() poll in a loop, so they see no
  /// difference. Applies to operations started later. Cannot fail. O(1).
  void set_latency_polls(std::uint32_t erase_polls, std::uint32_t program_polls) noexcept {
    erase_latency_ = erase_polls;
    program_latency_ = program_polls;
  }
  /// True while an operation runs (between its start and the poll() that
  /// ends it). Cannot fail. O(1).
  bool busy() const noexcept { return op_ != Op::kNone; }

  /// Device faults (one of each kind at a time; each stays until
  /// clear_faults()). fail_erase: erase(sector) returns kStorageError and
  /// leaves the sector untouched. fail_program_at: a program() call that
  /// covers byte `offset` programs the bytes before it and returns
  /// kStorageError. stick_bits_at_one: the bits of `mask` at byte `offset`
  /// stay 1 whatever is programmed, and program() still returns kOk (a worn
  /// cell: what read-back verification is for). Cannot fail. O(1).
  void fail_erase(std::size_t sector) noexcept { fail_erase_sector_ = sector; }
  void fail_program_at(std::size_t offset) noexcept { fail_program_offset_ = offset; }
  void stick_bits_at_one(std::size_t offset, std::uint8_t mask) noexcept {
    stuck_offset_ = offset;
    stuck_mask_ = mask;
  }
  void clear_faults() noexcept;

  /// ECC-style strictness: program() of a range that is not all 0xFF is
  /// refused (kStorageError, nothing programmed). Off by default (plain NOR:
  /// the bytes are ANDed). Cannot fail. O(1).
  void set_require_erased(bool on) noexcept { require_erased_ = on; }

  /// Cannot fail. O(1).
  const RamFlashCounters& counters() const noexcept { return counters_; }

 protected:
  /// `image` must hold sector_bytes * sector_count bytes and outlive the
  /// object; RamFlash<…> checks the geometry at compile time. The image is
  /// not touched here (RamFlash erases it).
  RamFlashBase(std::uint8_t* image, std::size_t sector_bytes, std::size_t sector_count,
               std::size_t program_unit) noexcept
      : image_(image), sector_bytes_(sector_bytes), sector_count_(sector_count), unit_(program_unit) {}
  ~RamFlashBase() = default;
  RamFlashBase(const RamFlashBase&) = delete;
  RamFlashBase& operator=(const RamFlashBase&) = delete;

 private:
  enum class Arm : std::uint8_t { kNone, kProgrammedBytes, kErase };
  enum class Op : std::uint8_t { kNone, kErase, kProgram };
  static constexpr std::size_t kNoFault = static_cast<std::size_t>(-1);

  // The overrides are inline (no key function), so that the vtable and the
  // type information go wherever a RamFlash<…> is used: code built with RTTI
  // (the tests) can then derive from this -fno-rtti archive's class.
  Status start_erase_sector(std::size_t sector) noexcept;
  Status start_program_bytes(std::size_t offset, const std::uint8_t* data, std::size_t size) noexcept;
  FlashPoll poll_operation() noexcept;
  void complete() noexcept;
  Status erase_sector(std::size_t sector) noexcept;
  Status program_bytes(std::size_t offset, const std::uint8_t* data, std::size_t size) noexcept;
  Status read_bytes(std::size_t offset, std::uint8_t* out, std::size_t size) noexcept;
  Status device_error() noexcept;
  Status rejected(Status s) noexcept;
  std::uint8_t random_byte() noexcept;
  void cut() noexcept;

  std::uint8_t* image_;
  std::size_t sector_bytes_;
  std::size_t sector_count_;
  std::size_t unit_;
  bool powered_ = true;
  bool require_erased_ = false;
  Arm arm_ = Arm::kNone;
  PowerCutDamage damage_ = PowerCutDamage::kNone;
  std::size_t arm_count_ = 0;  // bytes / erases still allowed before the cut
  std::uint32_t rng_ = 0;      // random_byte()'s Weyl sequence
  std::size_t fail_erase_sector_ = kNoFault;
  std::size_t fail_program_offset_ = kNoFault;
  std::size_t stuck_offset_ = kNoFault;
  std::uint8_t stuck_mask_ = 0;
  RamFlashCounters counters_{};
  // The running operation (start/poll) and the outcome of the last one.
  Op op_ = Op::kNone;
  FlashPoll last_ = FlashPoll::kDone;
  std::size_t op_at_ = 0;  // sector (erase) or offset (program)
  const std::uint8_t* op_data_ = nullptr;
  std::size_t op_size_ = 0;
  std::uint32_t op_left_ = 0;     // polls until it ends
  std::uint32_t op_latency_ = 0;  // its latency when started
  std::uint32_t erase_latency_ = 0;
  std::uint32_t program_latency_ = 0;
};

/// A RAM flash of kSectorCount sectors of kSectorBytes bytes, programmed in
/// units of kProgramUnit bytes. Memory: the image (kSectorBytes *
/// kSectorCount bytes) plus 112 bytes (Cortex-M4F; 168 on a 64-bit host),
/// in the object (place big ones in static storage). Starts erased (all 0xFF), powered, without faults.
template <std::size_t kSectorBytes, std::size_t kSectorCount, std::size_t kProgramUnit = 1>
class RamFlash final : public RamFlashBase {
  static_assert(kSectorBytes > 0 && kSectorCount > 0, "a flash has at least one non-empty sector");
  static_assert(kProgramUnit > 0 && (kProgramUnit & (kProgramUnit - 1)) == 0, "program unit: a power of two");
  static_assert(kSectorBytes % kProgramUnit == 0, "a sector holds whole program units");
  static_assert(kSectorCount <= static_cast<std::size_t>(-1) / kSectorBytes, "size overflows std::size_t");

 public:
  static constexpr std::size_t kSizeBytes = kSectorBytes * kSectorCount;

  /// Cannot fail. O(kSizeBytes) (the image is erased).
  // cppcheck-suppress uninitMemberVar ; erase_all() sets every byte of image_ (to 0xFF): a {} would write it twice
  RamFlash() noexcept : RamFlashBase(image_, kSectorBytes, kSectorCount, kProgramUnit) { erase_all(); }
  RamFlash(const RamFlash&) = delete;
  RamFlash& operator=(const RamFlash&) = delete;

 private:
  std::uint8_t image_[kSizeBytes];
};

}  // namespace iwpgpe::port
