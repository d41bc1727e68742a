// two_slot_store.cpp — TwoSlotStoreBase: finding the newest valid record,
// writing a record to the other slot (erase, payload, read-back, header,
// read-back), loading with fall-back. Portable: no OS header, no heap, no
// exceptions; built for Cortex-M4F too. The format is in two_slot_store.hpp.
#include <cstring>

#include "iwpgpe/crc32.hpp"
#include "iwpgpe/port/detail/storage_bytes.hpp"
#include "iwpgpe/port/two_slot_store.hpp"

namespace iwpgpe::port {
namespace {

using detail::bump;
using detail::get_le32;
using detail::put_le32;

constexpr std::size_t kChunk = 64;          // stack buffer for CRC passes and read-back
constexpr std::size_t kProgramChunk = kTwoSlotStepBytes;  // payload bytes per program() call (256: a multiple of any unit <= 64), as the sliced save's

// a is newer than b (serial-number arithmetic, RFC 1982 style).
constexpr bool newer(std::uint32_t a, std::uint32_t b) noexcept { return a != b && (a - b) < 0x80000000U; }

// The header fields at h[0..19]; the caller pads to the program unit.
void encode_header(std::uint8_t* h, std::uint32_t sequence, std::uint32_t length, std::uint32_t payload_crc) noexcept {
  put_le32(h + 0, kTwoSlotMagic);
  put_le32(h + 4, sequence);
  put_le32(h + 8, length);
  put_le32(h + 12, payload_crc);
  put_le32(h + 16, crc32(h, 16));
}

}  // namespace

struct TwoSlotStoreBase::Found {
  bool seen_something = false;  // a slot that is not erased (a record or debris)
  bool found = false;           // a valid record
  bool fits = false;            // its payload is in `out`
  bool older = false;           // a newer record was rejected on its payload CRC
  unsigned slot = 0;
  std::uint32_t sequence = 0;
  std::size_t length = 0;
};

// Both slots' headers, as a scan reads them: which hold a valid header (magic,
// header CRC, length), their fields, whether any slot is not erased, and the
// order to try them in (newest first; equal numbers: slot 0 first).
struct TwoSlotStoreBase::Headers {
  bool valid[2] = {false, false};
  std::uint32_t sequence[2] = {0, 0};
  std::uint32_t length[2] = {0, 0};
  std::uint32_t crc[2] = {0, 0};
  bool seen_something = false;  // a slot that is not erased (a record or debris)
  unsigned order[2] = {0, 1};
};

Status TwoSlotStoreBase::read_headers(Headers& out) noexcept {
  for (unsigned s = 0; s < 2U; ++s) {
    std::uint8_t h[kTwoSlotHeaderBytes];
    if (flash_.read(slot_offset(s), h, sizeof h) != Status::kOk) { return Status::kStorageError; }
    bool erased = true;
    for (const std::uint8_t b : h) { erased = erased && b == 0xFFU; }
    if (erased) { continue; }
    out.seen_something = true;
    out.sequence[s] = get_le32(h + 4);
    out.length[s] = get_le32(h + 8);
    out.crc[s] = get_le32(h + 12);
    out.valid[s] =
        get_le32(h + 0) == kTwoSlotMagic && get_le32(h + 16) == crc32(h, 16) && out.length[s] <= max_blob_bytes();
    if (!out.valid[s]) { bump(counters_.corrupt_records); }
  }
  const unsigned first = out.valid[0] && out.valid[1] && newer(out.sequence[1], out.sequence[0]) ? 1U : 0U;
  out.order[0] = first;
  out.order[1] = 1U - first;
  return Status::kOk;
}

Status TwoSlotStoreBase::check_flash() const noexcept {
  const std::size_t unit = flash_.program_unit_bytes();
  if (flash_.sector_bytes() != sector_bytes_ || unit == 0U || unit_ % unit != 0U) { return Status::kInvalidConfig; }
  const std::size_t sectors = flash_.sector_count();
  if (first_sector_ > sectors || sectors - first_sector_ < 2U * sectors_per_slot_) { return Status::kInvalidConfig; }
  return Status::kOk;
}

Status TwoSlotStoreBase::payload_crc(std::size_t offset, std::size_t length, std::uint8_t* out,
                                     std::uint32_t& crc) noexcept {
  if (out != nullptr) {
    if (flash_.read(offset, out, length) != Status::kOk) { return Status::kStorageError; }
    crc = crc32(out, length);
    return Status::kOk;
  }
  std::uint32_t c = kCrc32Initial;
  if (crc_range(offset, length, c) != Status::kOk) { return Status::kStorageError; }
  crc = crc32_finish(c);
  return Status::kOk;
}

Status TwoSlotStoreBase::crc_range(std::size_t offset, std::size_t length, std::uint32_t& crc) noexcept {
  std::uint8_t buf[kChunk];
  for (std::size_t done = 0; done < length;) {
    const std::size_t n = length - done < kChunk ? length - done : kChunk;
    if (flash_.read(offset + done, buf, n) != Status::kOk) { return Status::kStorageError; }
    crc = crc32_update(crc, buf, n);
    done += n;
  }
  return Status::kOk;
}

Status TwoSlotStoreBase::verify(std::size_t offset, const std::uint8_t* expected, std::size_t size) noexcept {
  std::uint8_t buf[kChunk];
  for (std::size_t done = 0; done < size;) {
    const std::size_t n = size - done < kChunk ? size - done : kChunk;
    if (flash_.read(offset + done, buf, n) != Status::kOk) { return Status::kStorageError; }
    if (std::memcmp(buf, expected + done, n) != 0) { return Status::kStorageError; }
    done += n;
  }
  return Status::kOk;
}

Status TwoSlotStoreBase::find_newest(std::uint8_t* out, std::size_t capacity, Found& found) noexcept {
  Headers hs;
  if (read_headers(hs) != Status::kOk) { return Status::kStorageError; }
  found.seen_something = hs.seen_something;
  const bool (&valid)[2] = hs.valid;
  const std::uint32_t (&sequence)[2] = hs.sequence;
  const std::uint32_t (&length)[2] = hs.length;
  const std::uint32_t (&crc)[2] = hs.crc;
  const unsigned (&order)[2] = hs.order;
  bool rejected = false;
  for (const unsigned s : order) {
    if (!valid[s]) { continue; }
    const bool fits = length[s] <= capacity;
    std::uint32_t actual = 0;
    const Status st = payload_crc(slot_offset(s) + header_region_, length[s],
                                  fits && length[s] > 0U ? out : nullptr, actual);
    if (st != Status::kOk) { return st; }
    if (actual != crc[s]) {
      bump(counters_.corrupt_records);
      rejected = true;
      continue;
    }
    found.found = true;
    found.fits = fits;
    found.older = rejected;
    found.slot = s;
    found.sequence = sequence[s];
    found.length = length[s];
    break;
  }
  known_ = true;
  known_has_record_ = found.found;
  known_slot_ = found.slot;
  known_sequence_ = found.sequence;
  return Status::kOk;
}

Status TwoSlotStoreBase::save_record(const std::uint8_t* data, std::size_t size) noexcept {
  if (check_flash() != Status::kOk) { return Status::kInvalidConfig; }
  if (data == nullptr && size > 0U) { return Status::kInvalidConfig; }
  if (size > max_blob_bytes()) { return Status::kTruncated; }
  if (!known_) {
    Found f;
    const Status st = find_newest(nullptr, 0, f);
    if (st != Status::kOk) { return st; }
  }
  // The newest record stays where it is whatever happens below (only the
  // target slot is touched), so what known_ says survives a failure.
  const unsigned target = known_has_record_ ? 1U - known_slot_ : 0U;
  const std::uint32_t sequence = known_has_record_ ? known_sequence_ + 1U : 1U;

  const std::size_t base = slot_offset(target);
  const std::size_t payload = base + header_region_;
  const std::size_t full = size - size % unit_;
  const std::size_t tail = size - full;
  const std::size_t used = header_region_ + full + (tail > 0U ? unit_ : 0U);
  const std::size_t sectors = (used + sector_bytes_ - 1U) / sector_bytes_;
  for (std::size_t i = 0; i < sectors; ++i) {  // the header's sector first
    if (flash_.erase(base / sector_bytes_ + i) != Status::kOk) { return Status::kStorageError; }
  }
  // The payload in pieces: CRC, program, read back (one pass over the blob).
  std::uint32_t crc = kCrc32Initial;
  for (std::size_t done = 0; done < full;) {
    const std::size_t n = full - done < kProgramChunk ? full - done : kProgramChunk;
    crc = crc32_update(crc, data + done, n);
    if (flash_.program(payload + done, data + done, n) != Status::kOk) { return Status::kStorageError; }
    if (verify(payload + done, data + done, n) != Status::kOk) { return Status::kStorageError; }
    done += n;
  }
  std::uint8_t unit_buf[kTwoSlotMaxProgramUnit];
  if (tail > 0U) {
    crc = crc32_update(crc, data + full, tail);
    std::memset(unit_buf, 0xFF, sizeof unit_buf);
    std::memcpy(unit_buf, data + full, tail);
    if (flash_.program(payload + full, unit_buf, unit_) != Status::kOk) { return Status::kStorageError; }
    if (verify(payload + full, unit_buf, tail) != Status::kOk) { return Status::kStorageError; }
  }
  crc = crc32_finish(crc);

  // The commit: the header, programmed last.
  std::memset(unit_buf, 0xFF, sizeof unit_buf);
  encode_header(unit_buf, sequence, static_cast<std::uint32_t>(size), crc);
  if (flash_.program(base, unit_buf, header_region_) != Status::kOk) { return Status::kStorageError; }
  if (verify(base, unit_buf, header_region_) != Status::kOk) { return Status::kStorageError; }

  known_ = true;
  known_has_record_ = true;
  known_slot_ = target;
  known_sequence_ = sequence;
  return Status::kOk;
}

Status TwoSlotStoreBase::counted_save(const std::uint8_t* data, std::size_t size) noexcept {
  if (saving()) { return detail::count_save(counters_, Status::kInvalidConfig); }
  return detail::count_save(counters_, save_record(data, size));
}

// ---- the sliced save: save_record()'s operations, one per step ----------

void TwoSlotStoreBase::plan_write() noexcept {
  target_ = known_has_record_ ? 1U - known_slot_ : 0U;
  sequence_ = known_has_record_ ? known_sequence_ + 1U : 1U;
  stage_ = Stage::kErase;
  cursor_ = 0;
  crc_ = kCrc32Initial;
}

Status TwoSlotStoreBase::begin_save(const std::uint8_t* data, std::size_t size) noexcept {
  Status st = Status::kOk;
  if (saving() || check_flash() != Status::kOk || (data == nullptr && size > 0U)) {
    st = Status::kInvalidConfig;
  } else if (size > max_blob_bytes()) {
    st = Status::kTruncated;
  }
  if (st != Status::kOk) { return detail::count_save(counters_, st); }
  save_data_ = data;
  save_size_ = size;
  in_flight_ = false;
  save_status_ = Status::kOk;
  if (known_) {
    plan_write();
    return Status::kOk;
  }
  // The scan, as find_newest(): the headers now, the payload CRCs as steps.
  Headers hs;
  if (read_headers(hs) != Status::kOk) { return detail::count_save(counters_, Status::kStorageError); }
  const bool (&valid)[2] = hs.valid;
  const std::uint32_t (&sequence)[2] = hs.sequence;
  const std::uint32_t (&length)[2] = hs.length;
  const std::uint32_t (&crc)[2] = hs.crc;
  const unsigned (&order)[2] = hs.order;
  scan_count_ = 0;
  for (const unsigned s : order) {
    if (!valid[s]) { continue; }
    scan_slot_[scan_count_] = s;
    scan_sequence_[scan_count_] = sequence[s];
    scan_length_[scan_count_] = length[s];
    scan_crc_[scan_count_] = crc[s];
    ++scan_count_;
  }
  scan_index_ = 0;
  cursor_ = 0;
  crc_ = kCrc32Initial;
  stage_ = Stage::kScan;
  if (scan_count_ == 0U) {
    known_ = true;
    known_has_record_ = false;
    plan_write();
  }
  return Status::kOk;
}

Status TwoSlotStoreBase::scan_step() noexcept {
  const unsigned c = scan_index_;
  const std::size_t length = scan_length_[c];
  const std::size_t n = length - cursor_ < kTwoSlotStepBytes ? length - cursor_ : kTwoSlotStepBytes;
  if (crc_range(slot_offset(scan_slot_[c]) + header_region_ + cursor_, n, crc_) != Status::kOk) {
    return Status::kStorageError;
  }
  cursor_ += n;
  if (cursor_ < length) { return Status::kOk; }
  if (crc32_finish(crc_) == scan_crc_[c]) {
    known_ = true;
    known_has_record_ = true;
    known_slot_ = scan_slot_[c];
    known_sequence_ = scan_sequence_[c];
    plan_write();
    return Status::kOk;
  }
  bump(counters_.corrupt_records);
  cursor_ = 0;
  crc_ = kCrc32Initial;
  if (++scan_index_ == scan_count_) {
    known_ = true;
    known_has_record_ = false;
    plan_write();
  }
  return Status::kOk;
}

Status TwoSlotStoreBase::start_next() noexcept {
  const std::size_t base = slot_offset(target_);
  const std::size_t payload = base + header_region_;
  const std::size_t full = save_size_ - save_size_ % unit_;
  const std::size_t tail = save_size_ - full;
  Status st = Status::kOk;
  if (stage_ == Stage::kErase) {
    const std::size_t used = header_region_ + full + (tail > 0U ? unit_ : 0U);
    const std::size_t sectors = (used + sector_bytes_ - 1U) / sector_bytes_;
    if (cursor_ < sectors) {
      st = flash_.start_erase(base / sector_bytes_ + cursor_);  // the header's sector first
    } else {
      stage_ = Stage::kPayload;
      cursor_ = 0;
    }
  }
  if (stage_ == Stage::kPayload) {
    if (cursor_ < full) {
      piece_ = full - cursor_ < kTwoSlotStepBytes ? full - cursor_ : kTwoSlotStepBytes;
      crc_ = crc32_update(crc_, save_data_ + cursor_, piece_);
      st = flash_.start_program(payload + cursor_, save_data_ + cursor_, piece_);
    } else if (tail > 0U) {
      stage_ = Stage::kTail;
      crc_ = crc32_update(crc_, save_data_ + full, tail);
      std::memset(unit_buf_, 0xFF, sizeof unit_buf_);
      std::memcpy(unit_buf_, save_data_ + full, tail);
      st = flash_.start_program(payload + full, unit_buf_, unit_);
    } else {
      stage_ = Stage::kHeader;
    }
  }
  if (stage_ == Stage::kHeader) {  // the commit: the header, programmed last
    std::memset(unit_buf_, 0xFF, sizeof unit_buf_);
    encode_header(unit_buf_, sequence_, static_cast<std::uint32_t>(save_size_), crc32_finish(crc_));
    st = flash_.start_program(base, unit_buf_, header_region_);
  }
  if (st != Status::kOk) { return Status::kStorageError; }
  in_flight_ = true;
  return Status::kOk;
}

SaveStep TwoSlotStoreBase::end_save(Status st) noexcept {
  stage_ = Stage::kIdle;
  in_flight_ = false;
  save_status_ = detail::count_save(counters_, st);
  return st == Status::kOk ? SaveStep::kDone : SaveStep::kFailed;
}

SaveStep TwoSlotStoreBase::step() noexcept {
  if (stage_ == Stage::kIdle) {
    save_status_ = Status::kInvalidConfig;
    return SaveStep::kFailed;
  }
  if (in_flight_) {
    const FlashPoll p = flash_.poll();
    if (p == FlashPoll::kBusy) { return SaveStep::kBusy; }
    in_flight_ = false;
    if (p != FlashPoll::kDone) { return end_save(Status::kStorageError); }
    // Done: read back what it programmed, move on.
    const std::size_t base = slot_offset(target_);
    const std::size_t full = save_size_ - save_size_ % unit_;
    Status st = Status::kOk;
    if (stage_ == Stage::kErase) {
      ++cursor_;
    } else if (stage_ == Stage::kPayload) {
      st = verify(base + header_region_ + cursor_, save_data_ + cursor_, piece_);
      cursor_ += piece_;
    } else if (stage_ == Stage::kTail) {
      st = verify(base + header_region_ + full, unit_buf_, save_size_ - full);
      stage_ = Stage::kHeader;
    } else {  // kHeader: committed once it reads back
      st = verify(base, unit_buf_, header_region_);
      if (st == Status::kOk) {
        known_ = true;
        known_has_record_ = true;
        known_slot_ = target_;
        known_sequence_ = sequence_;
      }
      return end_save(st);
    }
    if (st != Status::kOk) { return end_save(st); }
  }
  const Status st = stage_ == Stage::kScan ? scan_step() : start_next();
  return st == Status::kOk ? SaveStep::kBusy : end_save(st);
}

Status TwoSlotStoreBase::load_record(std::uint8_t* out, std::size_t capacity, std::size_t* size) noexcept {
  if (size == nullptr) { return Status::kInvalidConfig; }
  *size = 0;
  if (out == nullptr && capacity > 0U) { return Status::kInvalidConfig; }
  if (check_flash() != Status::kOk) { return Status::kInvalidConfig; }
  Found f;
  const Status st = find_newest(out, capacity, f);
  if (st != Status::kOk) { return st; }
  if (!f.found) { return f.seen_something ? Status::kCorruptData : Status::kNoData; }
  *size = f.length;
  if (!f.fits) { return Status::kTruncated; }
  if (f.older) { bump(counters_.older_record_loads); }
  return Status::kOk;
}

Status TwoSlotStoreBase::counted_load(std::uint8_t* out, std::size_t capacity, std::size_t* size) noexcept {
  if (saving()) {
    if (size != nullptr) { *size = 0; }
    return detail::count_load(counters_, Status::kInvalidConfig);
  }
  return detail::count_load(counters_, load_record(out, capacity, size));
}

}  // namespace iwpgpe::port
