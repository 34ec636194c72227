#include <scanvdb/io/Geometry.h>

#include <scanvdb/core/Error.h>

#include <algorithm>
#include <cctype>
#include <cmath>

namespace scanvdb::io {

Affine axisAlignedAffine(const std::array<double, 3>& spacing,
                         const std::array<double, 3>& origin) {
    Affine m{};
    for (int a = 0; a < 3; ++a) {
        m[std::size_t(a * 4 + a)] = spacing[std::size_t(a)];
        m[std::size_t(a * 4 + 3)] = origin[std::size_t(a)];
    }
    m[15] = 1.0;
    return m;
}

Affine convertFrame(const Affine& lps, WorldFrame frame) {
    Affine m = lps;
    if (frame == WorldFrame::RAS)
        for (int c = 0; c < 4; ++c) {
            m[std::size_t(c)] = -m[std::size_t(c)];
            m[std::size_t(4 + c)] = -m[std::size_t(4 + c)];
        }
    return m;
}

std::array<double, 3> applyAffine(const Affine& m, const std::array<double, 3>& ijk) {
    std::array<double, 3> w{};
    for (int r = 0; r < 3; ++r) {
        const double* row = &m[std::size_t(r * 4)];
        w[std::size_t(r)] = row[0] * ijk[0] + row[1] * ijk[1] + row[2] * ijk[2] + row[3];
    }
    return w;
}

double axisSpacing(const Affine& m, int c) {
    const double x = m[std::size_t(c)], y = m[std::size_t(4 + c)], z = m[std::size_t(8 + c)];
    return std::sqrt(x * x + y * y + z * z);
}

double linearDeterminant(const Affine& m) {
    return m[0] * (m[5] * m[10] - m[6] * m[9]) - m[1] * (m[4] * m[10] - m[6] * m[8]) +
           m[2] * (m[4] * m[9] - m[5] * m[8]);
}

std::string affineProblem(const Affine& m) {
    for (double v : m)
        if (!std::isfinite(v))
            return "is not finite";
    double scale = 0.0;
    for (int c = 0; c < 3; ++c)
        scale = std::max(scale, axisSpacing(m, c));
    // Relative to the largest voxel step: a map of 1e-5 mm voxels is fine, a flat one is not.
    if (!(std::abs(linearDeterminant(m)) > 1e-12 * scale * scale * scale) || m[12] != 0.0 ||
        m[13] != 0.0 || m[14] != 0.0 || m[15] != 1.0)
        return "is singular or not affine";
    return "";
}

} // namespace scanvdb::io
