// A bed tube of the thick-layer transient as a delay line (THICK_LAYER.md 3): tube k carries, in
// solid-body rotation, what column nh + k deposited, and releases it at the mirror column after its
// transit time tau_k = bed_area[k] / bed_flux[k] (the circle's time in the bed). The flux through a
// tube is constant in time, so first-in first-out by volume is first-in first-out by time: the tube
// is a queue of parcels (duration, mean composition), oldest first, of total duration tau.
//
// Conservation is exact by construction: a step pushes one parcel (what the layer deposited over
// the step, its quadrature mean) and pops the oldest dt of content; what the layer receives is the
// popped content's exact mean (thick_evolve.cpp).
#pragma once

#include <deque>

namespace drumseg {

class BedTube {
public:
    BedTube(double tau, double initial);
    double tau() const { return tau_; }
    // The content's mean composition: what a radial bin sees on this circle's arc in the bed at
    // this moment (THICK_LAYER.md 5).
    double mean() const { return content() / tau_; }
    // Sum of duration x composition: alpha in the tube per unit of its volume flux.
    double content() const;
    // Sum of duration x composition over the oldest s of content (0 <= s <= tau).
    double integral(double s) const;
    // One step of dt: the parcel (dt, mean) enters, the oldest dt leaves (a parcel split where needed;
    // for dt > tau what leaves includes the first dt - tau of the new parcel).
    void advance(double dt, double mean);

private:
    struct Parcel {
        double d, m;  // duration, mean composition
    };
    double tau_;
    std::deque<Parcel> q_;
};

}  // namespace drumseg
