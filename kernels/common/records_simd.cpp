/// @file records_simd.cpp
/// The release of this architecture's shared j-record block (RecordArena, simd_impl.hpp), compiled
/// once per SIMD architecture like the stages; kernels::release_records() calls it.
#include "kernels/common/simd_impl.hpp"

namespace jetsph::kernels::JETSPH_SIMD_NS {

void release_records() { record_arena().release(); }

}  // namespace jetsph::kernels::JETSPH_SIMD_NS
