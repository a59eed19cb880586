// A test hook into writeFileAtomic (internal): the kill tests stop a writer
// at each stage to prove that the destination is never torn.
#pragma once

namespace ft::detail {

/// Stages, in order: "created" (temporary opened), "filled" (all bytes
/// written and flushed), "synced" (fsync done, not yet renamed), "renamed".
using AtomicWriteHook = void (*)(const char* stage);
void setAtomicWriteHook(AtomicWriteHook hook);

}  // namespace ft::detail
