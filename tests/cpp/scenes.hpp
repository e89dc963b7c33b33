// The paper's scenes as Mixture data, shared by the C++ tests (all other coefficients 1).
#pragma once

#include "drumseg/closure.hpp"

namespace drumseg::test_scenes {

inline Mixture surface(double s) {  // c_a = s c_b (pred8)
    Mixture m;
    m.c_a = s;
    return m;
}
inline Mixture percolation(double p) {  // m_alpha = e^{p u}
    Mixture m;
    m.p = p;
    return m;
}
inline Mixture size_scene(double theta) {  // pred12-14
    Mixture m;
    m.g_ab = 1 + theta;
    m.g_ba = 1 - theta;
    return m;
}

}  // namespace drumseg::test_scenes
