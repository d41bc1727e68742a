// storage_templates.cpp — one explicit instantiation of each storage
// template (TwoSlotStore, RamFlash), so that every build of the archive —
// the Cortex-M ones included — compiles their header code with the
// library's flags, and the archive's nm check (no heap, no exceptions, no
// RTTI) covers it. The configuration is a typical on-chip one: 2 KiB
// sectors, 8-byte (double-word) programming, slots of 24 sectors (48 KiB,
// room for the 44 KB double-precision checkpoint).
#include "iwpgpe/port/ram_flash.hpp"
#include "iwpgpe/port/two_slot_store.hpp"

namespace iwpgpe::port {

template class TwoSlotStore<2048, 24, 8>;
template class RamFlash<2048, 48, 8>;

static_assert(TwoSlotStore<2048, 24, 8>::kMaxBlobBytes == 49128, "48 KiB slot minus a 24-byte header");

}  // namespace iwpgpe::port
