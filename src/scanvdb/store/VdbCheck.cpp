#include <scanvdb/store/VdbCheck.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/core/MappedFile.h>
#include <scanvdb/store/VdbChecksum.h>
#include <scanvdb/store/VdbWalker.h>

#include <openvdb/Metadata.h>
#include <openvdb/version.h>

#include <blosc.h>

#include <sys/mman.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <tuple>
#include <vector>

namespace scanvdb::store {

using namespace detail;

namespace {

/// The tree types openvdb::initialize() registers whose layout this walk knows (all the
/// standard 5-4-3 trees but the point grids).
bool layoutOf(const std::string& treeType, ValueLayout& out) {
    const std::string prefix = "Tree_", suffix = "_5_4_3";
    if (treeType.size() <= prefix.size() + suffix.size() || treeType.rfind(prefix, 0) != 0 ||
        treeType.compare(treeType.size() - suffix.size(), suffix.size(), suffix) != 0)
        return false;
    const std::string v =
        treeType.substr(prefix.size(), treeType.size() - prefix.size() - suffix.size());
    using L = ValueLayout::Leaf;
    if (v == "float")
        out = {4, 2, L::Values, false};
    else if (v == "double")
        out = {8, 2, L::Values, false};
    else if (v == "int32")
        out = {4, 0, L::Values, false};
    else if (v == "int64")
        out = {8, 0, L::Values, false};
    else if (v == "vec3s")
        out = {12, 6, L::Values, false};
    else if (v == "vec3d")
        out = {24, 6, L::Values, false};
    else if (v == "vec3i")
        out = {12, 0, L::Values, false};
    else if (v == "bool")
        out = {1, 0, L::Bool, true};
    else if (v == "mask")
        out = {1, 0, L::Mask, true};
    else
        return false;
    return true;
}

/// Byte size of the value of each fixed-size metadata type OpenVDB registers.
bool metadataSize(const std::string& type, std::size_t& size) {
    static const std::pair<const char*, std::size_t> table[] = {
        {"bool", 1},    {"double", 8},  {"float", 4},  {"int32", 4},  {"int64", 8},
        {"vec2i", 8},   {"vec2s", 8},   {"vec2d", 16}, {"vec3i", 12}, {"vec3s", 12},
        {"vec3d", 24},  {"vec4i", 16},  {"vec4s", 16}, {"vec4d", 32}, {"mat4s", 64},
        {"mat4d", 128}, {"ptidx32", 4}, {"ptidx64", 8}};
    for (const auto& [name, bytes] : table)
        if (type == name) {
            size = bytes;
            return true;
        }
    return false;
}

/// Doubles stored by each linear map type's read() (math/Maps.h).
bool linearMapDoubles(const std::string& type, std::size_t& count) {
    if (type == "AffineMap" || type == "UnitaryMap")
        count = 16;
    else if (type == "ScaleMap" || type == "UniformScaleMap")
        count = 15;
    else if (type == "ScaleTranslateMap" || type == "UniformScaleTranslateMap")
        count = 18;
    else if (type == "TranslationMap")
        count = 3;
    else
        return false;
    return true;
}

} // namespace

namespace detail {

VdbCheckSummary Walker::run() {
    header();
    metaMap(/*fileLevel=*/true);
    const std::uint32_t gridCount = get<std::uint32_t>("the grid count");
    if (gridCount > mSize / 64)
        fail("impossible grid count " + std::to_string(gridCount));
    std::vector<std::string> names;
    for (std::uint32_t g = 0; g < gridCount; ++g) {
        names.push_back(string("a grid name"));
        std::string type = string("a grid type");
        const std::string instanceOf = string("a grid's instance parent");
        const std::string halfSuffix = "_HalfFloat";
        if (type.size() > halfSuffix.size() &&
            type.compare(type.size() - halfSuffix.size(), halfSuffix.size(), halfSuffix) == 0)
            type.resize(type.size() - halfSuffix.size());
        const auto gridPos = get<std::int64_t>("the grid table");
        const auto blockPos = get<std::int64_t>("the grid table");
        const auto endPos = get<std::int64_t>("the grid table");
        // An instance has no buffers of its own: OpenVDB writes its block offset as 0.
        const bool instance = !instanceOf.empty();
        const bool blockOk =
            (instance && blockPos == 0) || (gridPos <= blockPos && blockPos <= endPos);
        if (!(std::int64_t(mPos) <= gridPos && gridPos <= endPos && blockOk &&
              endPos <= std::int64_t(mSize)))
            fail("grid " + std::to_string(g) + " has offsets outside the file or out of order");
        mPos = std::size_t(gridPos);
        mCounts = VdbGridCounts();
        grid(g, type, instance, blockPos, endPos);
        if (instance) {
            // OpenVDB's reader resolves the parent among the grids before this one.
            const auto parent = std::find(names.begin(), names.end() - 1, instanceOf);
            if (parent == names.end() - 1)
                fail("grid " + std::to_string(g) + " is an instance of '" + instanceOf +
                     "', which no earlier grid is");
            mCounts = mSummary.gridCounts[std::size_t(parent - names.begin())];
        }
        mCounts.storedName = names.back();
        mSummary.gridCounts.push_back(mCounts);
        mPos = std::size_t(endPos);
    }
    // One read allocates the tree nodes and, transiently, one block at a time (at most the
    // file's size). The walk has already tied every node to bytes of the file; this bound makes
    // the worst case explicit (a constant leaf of vec3d is about 64 times its stored size).
    const std::uint64_t limit = std::uint64_t(mSize) * 128 + (std::uint64_t(16) << 20);
    if (mSummary.treeBytes > limit)
        fail("its trees would take " + std::to_string(mSummary.treeBytes) + " bytes of memory, " +
             "more than a " + std::to_string(mSize) + "-byte file can hold");
    mSummary.grids = gridCount;
    if (mDepth == VdbCheckDepth::Everything)
        verifyChecksum();
    return mSummary;
}

void Walker::header() {
    if (mSize < 8 || get<std::int64_t>("the header") != std::int64_t(openvdb::OPENVDB_MAGIC))
        throw Error(mName, "not a VDB file");
    mVersion = get<std::uint32_t>("the header");
    if (mVersion < openvdb::OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION ||
        mVersion > openvdb::OPENVDB_FILE_VERSION)
        throw Error(mName, "VDB file format version " + std::to_string(mVersion) +
                               " is not one scanvdb can check (" +
                               std::to_string(openvdb::OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION) +
                               " to " + std::to_string(openvdb::OPENVDB_FILE_VERSION) + ")");
    get<std::uint32_t>("the header"); // library major version
    get<std::uint32_t>("the header"); // library minor version
    const auto hasOffsets = get<std::uint8_t>("the header");
    if (hasOffsets != 1)
        throw Error(mName, "VDB file has no grid offsets (a stream): scanvdb cannot check it");
    // OpenVDB parses the UUID as text (operator>>, which skips blanks): require its exact form.
    need(kUuidChars, "the header's UUID");
    mUuid.assign(reinterpret_cast<const char*>(mData + mPos), kUuidChars);
    for (std::size_t i = 0; i < kUuidChars; ++i) {
        const bool dash = i == 8 || i == 13 || i == 18 || i == 23;
        if (dash ? mUuid[i] != '-' : !std::isxdigit(static_cast<unsigned char>(mUuid[i])))
            fail("the header's UUID is malformed");
    }
    mPos += kUuidChars;
}

void Walker::metaMap(bool fileLevel) {
    const auto count = get<std::uint32_t>("a metadata count");
    if (count > mSize / 12)
        fail("impossible metadata count " + std::to_string(count));
    for (std::uint32_t m = 0; m < count; ++m) {
        const std::string name = string("a metadata name");
        const std::string type = string("a metadata type");
        const auto numBytes = get<std::uint32_t>("a metadata value");
        need(numBytes, "a metadata value");
        const std::size_t valuePos = mPos;
        std::size_t fixed = 0;
        if (type == "string") {
            if (fileLevel && name == kChecksumMetaName) {
                mChecksumOffset = mPos;
                mChecksumValue.assign(reinterpret_cast<const char*>(mData + mPos), numBytes);
            }
            skip(numBytes, "a metadata value");
        } else if (type == "__delayedload") {
            // OpenVDB's delayed read uses the tables under this name only (by name, then type).
            delayedLoadMetadata(numBytes, !fileLevel && name == "file_delayed_load");
        } else if (metadataSize(type, fixed)) {
            if (numBytes != fixed)
                fail("metadata '" + name + "' of type " + type + " holds " +
                     std::to_string(numBytes) + " bytes, not " + std::to_string(fixed));
            if (type == "bool") {
                // GridBase::saveFloatAsHalf() is this value (the descriptor's suffix is not
                // what the reader uses), and it decides how every value is stored.
                if (!fileLevel && name == "is_saved_as_half_float")
                    mHalf = mData[mPos] == 1;
                bools(1, "a bool metadata value");
            } else {
                skip(numBytes, "a metadata value");
            }
        } else if (!fileLevel && name == "is_saved_as_half_float") {
            fail("metadata is_saved_as_half_float has type " + type + ", not bool");
        } else if (openvdb::Metadata::isRegisteredType(type)) {
            fail("metadata '" + name + "' has type " + type + ", which scanvdb cannot check");
        } else {
            skip(numBytes, "a metadata value"); // unknown types are read as raw bytes
        }
        if (mPos != valuePos + numBytes)
            fail("metadata '" + name + "' has an inconsistent size");
    }
}

/// io::DelayedLoadMetadata::readValue: per-leaf masks and compressed sizes, Blosc-compressed
/// or raw, sized by a count that it allocates before it checks anything.
void Walker::delayedLoadMetadata(std::uint32_t numBytes, bool tablesOfGrid) {
    std::vector<unsigned char> masks, sizes;
    if (numBytes > 0) {
        const std::size_t end = mPos + numBytes;
        const auto count = get<std::uint32_t>("delayed-load metadata");
        // One entry per leaf, and every leaf takes more than 64 bytes of the file.
        if (count > mSize / 64)
            fail("delayed-load metadata claims " + std::to_string(count) + " leaves");
        auto table = [&](std::uint32_t stored, std::uint64_t bytes, std::vector<unsigned char>& out,
                         const char* what) {
            if (stored > 0) {
                out.resize(std::size_t(bytes));
                bloscTable(stored, out, what);
            } else {
                need(bytes, what);
                out.assign(mData + mPos, mData + mPos + bytes);
                mPos += std::size_t(bytes);
            }
        };
        table(get<std::uint32_t>("delayed-load metadata"), count, masks, "delayed-load masks");
        const auto sizeBytes = get<std::uint32_t>("delayed-load metadata");
        if (sizeBytes != 0xffffffffu)
            table(sizeBytes, std::uint64_t(count) * 8, sizes, "delayed-load sizes");
        if (mPos > end)
            fail("delayed-load metadata runs past its declared size");
        mPos = end;
    }
    if (!tablesOfGrid)
        return;
    // Empty tables are tables too: OpenVDB would index them by leaf all the same.
    mHasDelayed = true;
    mDelayedMasks = std::move(masks);
    mDelayedSizes.resize(sizes.size() / 8);
    if (!sizes.empty())
        std::memcpy(mDelayedSizes.data(), sizes.data(), mDelayedSizes.size() * 8);
}

/// One Blosc buffer of @a compressedBytes that must expand to exactly @a expectedBytes. Blosc
/// trusts the sizes in its own header: they must agree with the block's and the buffer must
/// pass Blosc's validation, or decompression reads or writes outside the buffers.
void Walker::bloscBlock(std::uint64_t compressedBytes, std::uint64_t expectedBytes, bool boolBytes,
                        const char* what, bool padded) {
    need(compressedBytes, what);
    if (compressedBytes < BLOSC_MIN_HEADER_LENGTH)
        fail(std::string(what) + ": Blosc block too short");
    const unsigned char* block = mData + mPos;
    std::size_t nbytes = 0, cbytes = 0, blocksize = 0;
    blosc_cbuffer_sizes(block, &nbytes, &cbytes, &blocksize);
    // points/StreamCompression pads buffers under 128 bytes to 128 before compressing.
    if (padded && nbytes == 128 && expectedBytes <= 128)
        expectedBytes = 128;
    if (nbytes != expectedBytes || cbytes != compressedBytes)
        fail(std::string(what) + ": Blosc block declares " + std::to_string(nbytes) + " bytes in " +
             std::to_string(cbytes) + ", expected " + std::to_string(expectedBytes) + " in " +
             std::to_string(compressedBytes));
    std::size_t validated = 0;
    if (blosc_cbuffer_validate(block, std::size_t(compressedBytes), &validated) != 0 ||
        validated != expectedBytes)
        fail(std::string(what) + ": invalid Blosc block");
    if (boolBytes && expectedBytes > 0) {
        // bool values must decode to 0 or 1; decoding also proves the block is sound.
        std::vector<unsigned char> out(expectedBytes);
        if (blosc_decompress_ctx(block, out.data(), out.size(), 1) != int(expectedBytes))
            fail(std::string(what) + ": Blosc block does not decompress");
        for (unsigned char b : out)
            if (b > 1)
                fail(std::string(what) + " holds a bool that is not 0 or 1");
    }
    mPos += std::size_t(compressedBytes);
}

void Walker::bloscTable(std::uint64_t compressedBytes, std::vector<unsigned char>& out,
                        const char* what) {
    const std::size_t at = mPos;
    bloscBlock(compressedBytes, out.size(), false, what, true);
    // A table under 128 bytes was padded to 128 before it was compressed.
    std::vector<unsigned char> decoded(std::max<std::size_t>(out.size(), 128));
    const int n = blosc_decompress_ctx(mData + at, decoded.data(), decoded.size(), 1);
    if (n < int(out.size()))
        fail(std::string(what) + ": Blosc block does not decompress");
    std::memcpy(out.data(), decoded.data(), out.size());
}

void Walker::transform() {
    std::string type = string("the transform type");
    if (type == "NonlinearFrustumMap") {
        finiteDoubles(6 + 2, "the frustum"); // bounding box, taper, depth
        type = string("the frustum's linear map type");
    }
    std::size_t doubles = 0;
    if (!linearMapDoubles(type, doubles))
        fail("unknown transform type '" + type + "'");
    finiteDoubles(doubles, "the transform");
}

void Walker::grid(std::size_t index, const std::string& type, bool instance, std::int64_t blockPos,
                  std::int64_t endPos) {
    const std::string which = "grid " + std::to_string(index);
    if (!layoutOf(type, mLayout)) {
        if (openvdb::Metadata::isRegisteredType(type) || type.rfind("Tree_", 0) == 0)
            throw Error(mName, "holds " + which + " of type " + type +
                                   ", which scanvdb cannot check or use");
        fail(which + " has unknown type '" + type + "'");
    }
    mCompression = get<std::uint32_t>("a grid's compression flags");
    if (mCompression & ~(kZip | kActiveMask | kBlosc))
        fail(which + " has unknown compression flags " + std::to_string(mCompression));
    mHalf = false;
    mHasDelayed = false;
    mDelayedMasks.clear();
    mDelayedSizes.clear();
    metaMap(/*fileLevel=*/false);
    if (!mLayout.halfSize)
        mHalf = false; // only real types are stored as half
    transform();
    if (instance) {
        if (mPos != std::size_t(endPos))
            fail(which + " (an instance) has trailing bytes");
        return;
    }
    // Topology (tree/Tree.h, RootNode.h, InternalNode.h readTopology).
    // OpenVDB only warns (on stderr) about other counts, then reads one buffer anyway.
    if (get<std::int32_t>("the tree's buffer count") != 1)
        fail(which + " has a buffer count other than 1");
    const std::size_t v = mLayout.size;
    if (mLayout.boolValues)
        bools(1, "the background");
    else
        skip(v, "the background");
    const auto numTiles = get<std::uint32_t>("the root's tile count");
    const auto numChildren = get<std::uint32_t>("the root's child count");
    const std::uint64_t tileBytes = 12 + v + 1;
    if (numTiles > (mSize - mPos) / tileBytes)
        fail(which + " claims " + std::to_string(numTiles) + " root tiles");
    if (numChildren > (mSize - mPos) / 4096)
        fail(which + " claims " + std::to_string(numChildren) + " root children");
    // The root table is a std::map: keys that are not aligned, repeat or come out of order
    // would pair the topology with the wrong buffers (the buffers are read in key order).
    constexpr int kRootChildDim = 1 << 12;
    auto readOrigin = [&](const char* what) {
        const auto x = get<std::int32_t>(what), y = get<std::int32_t>(what),
                   z = get<std::int32_t>(what);
        for (std::int32_t c : {x, y, z})
            if ((c & (kRootChildDim - 1)) != 0 || c < -(1 << 30) || c > (1 << 30))
                fail(std::string(what) + " is not a valid node origin");
        return std::make_tuple(int(x), int(y), int(z));
    };
    std::set<std::tuple<int, int, int>> tiles;
    for (std::uint32_t t = 0; t < numTiles; ++t) {
        const auto o = readOrigin("a root tile");
        if (!tiles.empty() && !(*tiles.rbegin() < o))
            fail("root tiles out of order");
        tiles.insert(o);
        if (mLayout.boolValues)
            bools(1, "a root tile value");
        else
            skip(v, "a root tile value");
        need(1, "a root tile's active flag");
        if (mData[mPos] == 1)
            countTile(o, kRootChildDim);
        bools(1, "a root tile's active flag");
    }
    mLeafActive.clear();
    mLeafOrigins.clear();
    std::tuple<int, int, int> last;
    for (std::uint32_t c = 0; c < numChildren; ++c) {
        mOrigin = readOrigin("a root child");
        if ((c > 0 && !(last < mOrigin)) || tiles.count(mOrigin))
            fail("root children out of order");
        last = mOrigin;
        internalTopology(5);
    }
    if (mPos != std::size_t(blockPos))
        fail(which + "'s topology ends at byte " + std::to_string(mPos) + ", not at its buffers (" +
             std::to_string(blockPos) + ")");
    // At Structure depth the delayed-load tables replace the walk of the buffers.
    if (mDepth == VdbCheckDepth::Structure && seekBuffers(which, endPos))
        return;
    // Buffers (LeafNode*.h readBuffers), one per leaf in the same order.
    for (std::size_t l = 0; l < mLeafActive.size(); ++l) {
        if (mLayout.leaf == ValueLayout::Leaf::Values) {
            skip(64, "a leaf's value mask"); // seeked over: the topology's copy is used
            compressedValues(512, mLeafActive[l], "a leaf's values");
        } else {
            if (mLayout.leaf == ValueLayout::Leaf::Bool)
                skip(64, "a leaf's value mask");
            else
                skip(64, "a leaf's mask");
            const auto x = get<std::int32_t>("a leaf origin"),
                       y = get<std::int32_t>("a leaf origin"),
                       z = get<std::int32_t>("a leaf origin");
            if (std::make_tuple(int(x), int(y), int(z)) != mLeafOrigins[l])
                fail("a leaf's stored origin differs from its place in the tree");
            if (mLayout.leaf == ValueLayout::Leaf::Bool)
                skip(64, "a leaf's values");
        }
    }
    if (mPos != std::size_t(endPos))
        fail(which + "'s buffers end at byte " + std::to_string(mPos) + ", not at its end (" +
             std::to_string(endPos) + ")");
    // The delayed-load tables must fit the buffers too, so that a file that passes every check
    // passes the structure's, and a delayed-load read of it finds every leaf where it is.
    if (mDepth == VdbCheckDepth::Everything) {
        mPos = std::size_t(blockPos);
        seekBuffers(which, endPos);
        mPos = std::size_t(endPos);
    }
}

void Walker::countTile(const std::tuple<int, int, int>& origin, int width) {
    const std::array<int, 3> lo{std::get<0>(origin), std::get<1>(origin), std::get<2>(origin)};
    mCounts.activeVoxels += std::uint64_t(width) * std::uint64_t(width) * std::uint64_t(width);
    mCounts.include(lo, {lo[0] + width - 1, lo[1] + width - 1, lo[2] + width - 1});
}

std::uint16_t Walker::countLeaf(const std::tuple<int, int, int>& origin,
                                const std::uint64_t (&words)[8]) {
    ++mCounts.leaves;
    const std::uint64_t before = mCounts.activeVoxels;
    // Word x holds the 64 voxels (y, z) of the slab x, bit y * 8 + z (LeafNode::coordToOffset).
    std::uint64_t any = 0;
    int x0 = 8, x1 = -1;
    for (int x = 0; x < 8; ++x) {
        if (!words[x])
            continue;
        mCounts.activeVoxels += std::uint64_t(__builtin_popcountll(words[x]));
        any |= words[x];
        x0 = std::min(x0, x);
        x1 = x;
    }
    const auto active = std::uint16_t(mCounts.activeVoxels - before);
    if (!any)
        return active;
    std::uint64_t zBits = any;
    zBits |= zBits >> 32;
    zBits |= zBits >> 16;
    zBits |= zBits >> 8;
    zBits &= 0xff;
    const int y0 = __builtin_ctzll(any) / 8, y1 = (63 - __builtin_clzll(any)) / 8;
    const int z0 = __builtin_ctzll(zBits), z1 = 63 - __builtin_clzll(zBits);
    const int ox = std::get<0>(origin), oy = std::get<1>(origin), oz = std::get<2>(origin);
    mCounts.include({ox + x0, oy + y0, oz + z0}, {ox + x1, oy + y1, oz + z1});
    return active;
}

/// InternalNode<ChildT, log2Dim>::readTopology; children are InternalNode<.., 4> below 5 and
/// leaves below 4.
void Walker::internalTopology(int log2Dim) {
    const std::size_t numValues = std::size_t(1) << (3 * log2Dim);
    const auto childMask = mask(numValues, "an internal node's child mask");
    const auto valueMask = mask(numValues, "an internal node's value mask");
    for (std::size_t w = 0; w < childMask.size(); ++w)
        if (childMask[w] & valueMask[w])
            fail("an internal node has values where it has children");
    compressedValues(numValues, countOn(valueMask), "an internal node's values");
    const int childTotal = log2Dim == 5 ? 4 + 3 : 3; // log2 of the child's width in voxels
    const int dim = 1 << log2Dim;
    const auto origin = mOrigin;
    for (std::size_t w = 0; w < valueMask.size(); ++w) {
        for (std::uint64_t bits = valueMask[w]; bits; bits &= bits - 1) {
            const std::size_t i = w * 64 + std::size_t(__builtin_ctzll(bits));
            const int x = int(i >> (2 * log2Dim)), y = int((i >> log2Dim) & (dim - 1)),
                      z = int(i & (dim - 1));
            countTile(std::make_tuple(std::get<0>(origin) + (x << childTotal),
                                      std::get<1>(origin) + (y << childTotal),
                                      std::get<2>(origin) + (z << childTotal)),
                      1 << childTotal);
        }
    }
    for (std::size_t w = 0; w < childMask.size(); ++w) {
        for (std::uint64_t bits = childMask[w]; bits; bits &= bits - 1) {
            const std::size_t i = w * 64 + std::size_t(__builtin_ctzll(bits));
            // offset i = x * dim^2 + y * dim + z (InternalNode::offsetToLocalCoord)
            const int x = int(i >> (2 * log2Dim)), y = int((i >> log2Dim) & (dim - 1)),
                      z = int(i & (dim - 1));
            const auto childOrigin = std::make_tuple(std::get<0>(origin) + (x << childTotal),
                                                     std::get<1>(origin) + (y << childTotal),
                                                     std::get<2>(origin) + (z << childTotal));
            if (log2Dim == 5) {
                mOrigin = childOrigin;
                internalTopology(4);
            } else {
                std::uint64_t words[8];
                need(sizeof(words), "a leaf's value mask");
                std::memcpy(words, mData + mPos, sizeof(words));
                mPos += sizeof(words);
                mLeafActive.push_back(countLeaf(childOrigin, words));
                // Only leaves that store their origin in their buffer have it checked: a
                // value leaf's is not kept (12 bytes a leaf of a grid of millions).
                if (mLayout.leaf != ValueLayout::Leaf::Values)
                    mLeafOrigins.push_back(childOrigin);
                ++mSummary.leaves;
                mSummary.treeBytes += 512 * mLayout.size + 128;
            }
        }
    }
    mSummary.treeBytes += numValues * std::max<std::size_t>(8, mLayout.size) + numValues / 4 + 64;
}

/// io::readCompressedValues: a metadata byte, inactive values, a selection mask, then the
/// (active) values through readData / HalfReader.
void Walker::compressedValues(std::size_t count, std::size_t activeCount, const char* what) {
    const auto meta = get<std::uint8_t>(what);
    if (meta > kNoMaskAndAllVals)
        fail(std::string(what) + " have an unknown compression tag");
    const std::size_t v = mLayout.size;
    auto inactive = [&] {
        if (mLayout.boolValues)
            bools(1, what);
        else
            skip(v, what);
    };
    if (meta == kNoMaskAndOneInactiveVal || meta == kMaskAndOneInactiveVal ||
        meta == kMaskAndTwoInactiveVals)
        inactive();
    if (meta == kMaskAndTwoInactiveVals)
        inactive();
    if (meta == kMaskAndNoInactiveVals || meta == kMaskAndOneInactiveVal ||
        meta == kMaskAndTwoInactiveVals)
        skip(count / 8, what); // selection mask
    std::size_t stored = count;
    if ((mCompression & kActiveMask) && meta != kNoMaskAndAllVals)
        stored = activeCount;
    if (mHalf) {
        if (stored < 1)
            return; // HalfReader reads nothing for no values
        dataBlock(std::uint64_t(stored) * mLayout.halfSize, what);
    } else {
        dataBlock(std::uint64_t(stored) * v, what);
    }
}

/// io::readData: raw bytes, or a Blosc/zlib block behind its signed 64-bit size (negative:
/// stored uncompressed, which OpenVDB reads into the buffer before it checks the size).
void Walker::dataBlock(std::uint64_t bytes, const char* what) {
    if (!(mCompression & (kBlosc | kZip))) {
        if (mLayout.boolValues)
            bools(std::size_t(bytes), what);
        else
            skip(bytes, what);
        return;
    }
    const auto n = get<std::int64_t>(what);
    if (n <= 0) {
        // The magnitude in unsigned arithmetic: -n overflows for the smallest int64.
        const std::uint64_t stored = std::uint64_t(0) - std::uint64_t(n);
        if (stored != bytes)
            fail(std::string(what) + ": an uncompressed block of " + std::to_string(stored) +
                 " bytes where " + std::to_string(bytes) + " belong");
        if (mLayout.boolValues)
            bools(std::size_t(bytes), what);
        else
            skip(bytes, what);
    } else if (mCompression & kBlosc) {
        bloscBlock(std::uint64_t(n), bytes, mLayout.boolValues, what);
    } else {
        skip(std::uint64_t(n), what); // zlib: OpenVDB checks the expanded size itself
    }
}

void Walker::verifyChecksum() {
    if (mChecksumValue.size() != kChecksumChars)
        return;
    mSummary.uuid = mUuid;
    mSummary.checksumOffset = mChecksumOffset;
    mSummary.checksumLength = kChecksumChars;
    if (mChecksumValue == checksumPlaceholder())
        return;
    // A checksum applies to the file scanvdb wrote: another program that rewrites the file
    // (a new UUID) and copies the file metadata along carries a stale one, which is ignored.
    if (mChecksumValue.compare(0, kUuidChars, mUuid) != 0)
        return;
    const std::string stored = mChecksumValue.substr(kUuidChars + 1);
    const std::string actual = crcHex(mData, mSize, mChecksumOffset, kChecksumChars, mReadBehind);
    if (stored != actual)
        throw Error(mName, "checksum mismatch (stored " + stored + ", computed " + actual +
                               "): the file was damaged after scanvdb wrote it");
    mSummary.checksummed = true;
}

} // namespace detail

VdbCheckSummary checkVdbBytes(const unsigned char* data, std::size_t size, const std::string& name,
                              VdbCheckDepth depth, const ReadBehind& readBehind) {
    static const unsigned char empty = 0;
    return Walker(data ? data : &empty, data ? size : 0, name, depth, readBehind).run();
}

VdbCheckSummary checkVdbFile(const std::filesystem::path& path, VdbCheckDepth depth) {
    core::MappedFile file(path);
    // The structure is a small part of a large file, found by seeking: without this advice
    // each page fault reads the device's whole read-ahead window (megabytes) around it.
    if (depth == VdbCheckDepth::Structure && file.data())
        ::madvise(file.data(), file.size(), MADV_RANDOM);
    return checkVdbBytes(file.data(), file.size(), path.string(), depth,
                         [&file](std::size_t from, std::size_t to) { file.release(from, to); });
}

} // namespace scanvdb::store
