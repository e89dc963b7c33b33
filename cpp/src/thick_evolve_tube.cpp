#include "drumseg/thick_evolve_tube.hpp"

#include <algorithm>

namespace drumseg {

BedTube::BedTube(double tau, double initial) : tau_(tau) { q_.push_back({tau, initial}); }

double BedTube::content() const {
    double s = 0.0;
    for (const Parcel& p : q_) s += p.d * p.m;
    return s;
}

double BedTube::integral(double s) const {
    double sum = 0.0;
    for (const Parcel& p : q_) {
        if (s <= 0.0) break;
        const double take = std::min(s, p.d);
        sum += take * p.m;
        s -= take;
    }
    return sum;
}

void BedTube::advance(double dt, double mean) {
    q_.push_back({dt, mean});
    double out = dt;
    while (out > 0.0 && q_.size() > 1) {
        Parcel& p = q_.front();
        if (p.d <= out) {
            out -= p.d;
            q_.pop_front();
        } else {
            p.d -= out;
            out = 0.0;
        }
    }
    // Rounding: the durations add up to tau to the last bits; keep the sum exactly tau so that
    // mean() and the tube's inventory stay consistent (the correction is ~1e-16 tau).
    double total = 0.0;
    for (const Parcel& p : q_) total += p.d;
    q_.back().d += tau_ - total;
}

}  // namespace drumseg
