#pragma once

/// @file VdbWalker.h
/// @brief The walk behind checkVdbBytes() (VdbCheck.h), shared by its source files: the walk
/// of every byte (VdbCheck.cpp) and the seek over leaf buffers that a delayed-load read does
/// (VdbCheckSeek.cpp). Internal to store/.

#include <scanvdb/core/Error.h>
#include <scanvdb/store/VdbCheck.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <tuple>
#include <vector>

namespace scanvdb::store::detail {

// The per-grid compression flags and the per-block metadata byte of io/Compression.h.
constexpr std::uint32_t kZip = 0x1, kActiveMask = 0x2, kBlosc = 0x4;
enum : std::uint8_t {
    kNoMaskOrInactiveVals,
    kNoMaskAndMinusBg,
    kNoMaskAndOneInactiveVal,
    kMaskAndNoInactiveVals,
    kMaskAndOneInactiveVal,
    kMaskAndTwoInactiveVals,
    kNoMaskAndAllVals
};

/// How the values of one tree type are stored.
struct ValueLayout {
    std::size_t size = 0;     ///< sizeof(ValueType)
    std::size_t halfSize = 0; ///< stored size when saved as half; 0: not a real type
    enum class Leaf { Values, Bool, Mask } leaf = Leaf::Values;
    bool boolValues = false; ///< values are C++ bools: every stored byte must be 0 or 1
};

class Walker {
public:
    Walker(const unsigned char* data, std::size_t size, const std::string& name,
           VdbCheckDepth depth, const ReadBehind& readBehind = {})
        : mData(data), mSize(size), mName(name), mDepth(depth), mReadBehind(readBehind) {}

    VdbCheckSummary run();

private:
    [[noreturn]] void fail(const std::string& what) const {
        throw Error(mName, "cannot read VDB (corrupt or truncated?): " + what + " at byte " +
                               std::to_string(mPos));
    }
    void need(std::uint64_t bytes, const char* what) {
        if (bytes > mSize - mPos)
            fail(std::string(what) + " runs past the end of the file");
        if (mReadBehind && mPos >= mReleased + 2 * kReadBehindStep) {
            mReadBehind(mReleased, mPos - kReadBehindStep);
            mReleased = mPos - kReadBehindStep;
        }
    }
    template <typename T> T get(const char* what) {
        need(sizeof(T), what);
        T v;
        std::memcpy(&v, mData + mPos, sizeof(T));
        mPos += sizeof(T);
        return v;
    }
    void skip(std::uint64_t bytes, const char* what) {
        need(bytes, what);
        mPos += std::size_t(bytes);
    }
    std::string string(const char* what) {
        const std::uint32_t len = get<std::uint32_t>(what);
        need(len, what);
        std::string s(reinterpret_cast<const char*>(mData + mPos), len);
        mPos += len;
        return s;
    }
    /// Bytes that C++ reads as bool must be 0 or 1 (anything else is undefined behaviour).
    void bools(std::size_t count, const char* what) {
        need(count, what);
        for (std::size_t i = 0; i < count; ++i)
            if (mData[mPos + i] > 1)
                fail(std::string(what) + " holds a bool that is not 0 or 1");
        mPos += count;
    }
    void finiteDoubles(std::size_t count, const char* what) {
        for (std::size_t i = 0; i < count; ++i)
            if (!std::isfinite(get<double>(what)))
                fail(std::string(what) + " holds a non-finite number");
    }
    /// A node mask of @a bits bits; returns its words (bit i of word i/64 is position i).
    std::vector<std::uint64_t> mask(std::size_t bits, const char* what) {
        std::vector<std::uint64_t> words(bits / 64);
        need(words.size() * 8, what);
        std::memcpy(words.data(), mData + mPos, words.size() * 8);
        mPos += words.size() * 8;
        return words;
    }
    static std::size_t countOn(const std::vector<std::uint64_t>& words) {
        std::size_t n = 0;
        for (std::uint64_t w : words)
            n += std::size_t(__builtin_popcountll(w));
        return n;
    }

    void header();
    void metaMap(bool fileLevel);
    /// @a tablesOfGrid: these are the grid's own tables, which a delayed-load read uses.
    void delayedLoadMetadata(std::uint32_t numBytes, bool tablesOfGrid);
    /// Checks a Blosc block as bloscBlock() does, then decodes it into @a out.
    void bloscTable(std::uint64_t compressedBytes, std::vector<unsigned char>& out,
                    const char* what);
    void bloscBlock(std::uint64_t compressedBytes, std::uint64_t expectedBytes, bool boolBytes,
                    const char* what, bool padded = false);
    /// VdbCheckDepth::Structure: steps over the grid's leaf buffers as OpenVDB's delayed-load
    /// read seeks over them (VdbCheckSeek.cpp), reading none of their bytes; false where that
    /// read would read some of them (then every byte is walked).
    bool seekBuffers(const std::string& which, std::int64_t endPos);
    void transform();
    void grid(std::size_t index, const std::string& type, bool instance, std::int64_t blockPos,
              std::int64_t endPos);
    void compressedValues(std::size_t count, std::size_t activeCount, const char* what);
    void dataBlock(std::uint64_t bytes, const char* what);
    void internalTopology(int log2Dim);
    /// Adds an active tile of @a width^3 voxels at @a origin to mCounts.
    void countTile(const std::tuple<int, int, int>& origin, int width);
    /// Adds a leaf with the value mask @a words to mCounts; returns its active voxels.
    std::uint16_t countLeaf(const std::tuple<int, int, int>& origin,
                            const std::uint64_t (&words)[8]);
    void verifyChecksum();

    const unsigned char* mData;
    std::size_t mSize;
    const std::string& mName;
    VdbCheckDepth mDepth;
    ReadBehind mReadBehind;
    std::size_t mReleased = 0; ///< reported to mReadBehind up to here
    std::size_t mPos = 0;
    std::uint32_t mVersion = 0;
    std::string mUuid;
    // The grid being walked.
    std::uint32_t mCompression = 0;
    bool mHalf = false;
    ValueLayout mLayout;
    /// Per leaf in file (= buffer) order: its active voxels, from the topology's value mask.
    std::vector<std::uint16_t> mLeafActive;
    /// Per leaf, for layouts whose buffers repeat the leaf's origin (empty for value leaves).
    std::vector<std::tuple<int, int, int>> mLeafOrigins;
    std::tuple<int, int, int> mOrigin{0, 0, 0}; ///< of the internal node being walked
    /// The grid's delayed-load metadata (io/DelayedLoadMetadata.h), decoded: per leaf, the
    /// compression tag and the compressed size of its values. Present: it was in the file.
    bool mHasDelayed = false;
    std::vector<unsigned char> mDelayedMasks;
    std::vector<std::int64_t> mDelayedSizes;
    // The checksum found in the file metadata.
    std::size_t mChecksumOffset = 0;
    std::string mChecksumValue;
    VdbGridCounts mCounts; ///< of the grid being walked
    VdbCheckSummary mSummary;
};

} // namespace scanvdb::store::detail
