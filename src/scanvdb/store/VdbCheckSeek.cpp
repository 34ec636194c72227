/// @file VdbCheckSeek.cpp
/// @brief VdbCheckDepth::Structure: the leaf buffers of a grid stepped over as OpenVDB's
/// delayed-load read seeks over them, from the grid's delayed-load tables, without reading them.

#include <scanvdb/store/VdbWalker.h>

namespace scanvdb::store::detail {

/// LeafNode::readBuffers with a memory-mapped stream skips each leaf (skipCompressedValues,
/// io::readCompressedValues with no destination): the value mask, the compression tag (taken
/// from the delayed-load table when the grid is mask-compressed, else no tag), the inactive
/// values and the selection mask that tag implies, then the values: the delayed-load table's
/// compressed size when the grid is compressed, else their raw size. OpenVDB reads nothing
/// from the file on the way, so neither does this; it checks the two things OpenVDB trusts:
/// that each table has one entry per leaf of the topology (it indexes them by leaf), and that
/// the extents add up to exactly the grid's buffers, so every leaf's position is in the file.
bool Walker::seekBuffers(const std::string& which, std::int64_t endPos) {
    if (mLayout.leaf != ValueLayout::Leaf::Values)
        return false; // bool and mask leaves are read whole, delayed or not
    const bool compressed = (mCompression & (kBlosc | kZip)) != 0;
    const bool masked = (mCompression & kActiveMask) != 0;
    const std::size_t leaves = mLeafActive.size();
    if (!mHasDelayed) {
        if (masked || compressed)
            return false; // OpenVDB reads each tag or block size from the file: walk it all
    } else if (mDelayedMasks.size() != leaves || (compressed && mDelayedSizes.size() != leaves)) {
        fail(which + "'s delayed-load tables hold " + std::to_string(mDelayedMasks.size()) +
             " masks and " + std::to_string(mDelayedSizes.size()) + " sizes for " +
             std::to_string(leaves) + " leaves");
    }
    const std::uint64_t end = std::uint64_t(endPos);
    const std::uint64_t v = mLayout.size, stored = mHalf ? mLayout.halfSize : v;
    std::uint64_t pos = mPos;
    for (std::size_t l = 0; l < leaves; ++l) {
        std::uint8_t tag = kNoMaskAndAllVals;
        if (masked && mHasDelayed) {
            tag = mDelayedMasks[l];
            if (tag > kNoMaskAndAllVals)
                fail(which + "'s delayed-load table gives leaf " + std::to_string(l) +
                     " an unknown compression tag");
        }
        std::uint64_t extent = 64 + 1; // value mask, tag
        if (tag == kNoMaskAndOneInactiveVal || tag == kMaskAndOneInactiveVal ||
            tag == kMaskAndTwoInactiveVals)
            extent += v;
        if (tag == kMaskAndTwoInactiveVals)
            extent += v;
        if (tag == kMaskAndNoInactiveVals || tag == kMaskAndOneInactiveVal ||
            tag == kMaskAndTwoInactiveVals)
            extent += 64; // selection mask
        const std::uint64_t count = masked && tag != kNoMaskAndAllVals ? mLeafActive[l] : 512;
        if (!(mHalf && count < 1)) { // HalfReader skips nothing for no values
            if (compressed) {
                const std::int64_t size = mDelayedSizes[l];
                if (size < 0 || std::uint64_t(size) > end - pos)
                    fail(which + "'s delayed-load table gives leaf " + std::to_string(l) +
                         " an impossible size " + std::to_string(size));
                extent += std::uint64_t(size);
            } else {
                extent += count * stored;
            }
        }
        if (extent > end - pos)
            fail(which + "'s leaf " + std::to_string(l) +
                 ", as its delayed-load tables size it, runs past the grid's end");
        pos += extent;
    }
    if (pos != end)
        fail(which + "'s leaf buffers, as its delayed-load tables size them, end at byte " +
             std::to_string(pos) + ", not at its end (" + std::to_string(end) + ")");
    mPos = std::size_t(end);
    if (mDepth == VdbCheckDepth::Structure)
        ++mSummary.gridsSeeked;
    return true;
}

} // namespace scanvdb::store::detail
