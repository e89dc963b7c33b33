// batch.hpp: how a batch stops. A cancel flag stops the pool between points and throws
// Cancelled; a poll that asks for a stop makes solve_batch return after the join; any
// exception of a point other than invalid_argument (bad_alloc, runtime_error) is carried
// out of the pool and rethrown, with 1 worker and with many, and the pool stops early.
#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <new>
#include <stdexcept>
#include <thread>
#include <vector>

#include "drumseg/batch.hpp"
#include "drumseg/status.hpp"

using namespace drumseg;

namespace {

// n size-scene points at fill 0.3 (a shooting per point: ~ms each), every point costly enough
// that a stop is visible in the count of points reached.
struct Map {
    explicit Map(std::size_t n)
        : g_aa(n, 1.0), g_ab(n, 1.3), g_ba(n, 0.7), g_bb(n, 1.0), c_a(n, 1.0), c_b(n, 1.0), p(n, 0.0), a(n, 1.0),
          Phi(n), fill(n, 0.3), out(1, std::vector<double>(n, NAN)), status(n, 99) {
        for (std::size_t i = 0; i < n; ++i) Phi[i] = 0.05 + 0.9 * static_cast<double>(i) / static_cast<double>(n);
        ptrs.push_back(out[0].data());
    }
    BatchParams params() const {
        return BatchParams{g_aa.data(), g_ab.data(), g_ba.data(), g_bb.data(), c_a.data(),
                           c_b.data(),  p.data(),    a.data(),    Phi.data(),  fill.data(), Phi.size()};
    }
    std::size_t reached() const {
        std::size_t k = 0;
        for (int s : status) k += s != 99;
        return k;
    }
    std::vector<double> g_aa, g_ab, g_ba, g_bb, c_a, c_b, p, a, Phi, fill;
    std::vector<std::vector<double>> out;
    std::vector<double*> ptrs;
    std::vector<int> status;
};

const std::vector<Output> INDEX_ONLY = {Output::index};

struct FaultGuard {
    FaultGuard(long index, int kind) { testing::inject_batch_fault(index, kind); }
    ~FaultGuard() { testing::inject_batch_fault(-1, 0); }
};

}  // namespace

TEST_CASE("solve_batch: a cancel flag set before the call throws Cancelled and reaches no point", "[batch]") {
    Map map(200);
    std::atomic<bool> cancel{true};
    BatchControl control;
    control.cancel = &cancel;
    for (int workers : {1, 2}) {
        CHECK_THROWS_AS(solve_batch(map.params(), SolveOptions{}, INDEX_ONLY, map.ptrs.data(), map.status.data(),
                                    workers, false, control),
                        Cancelled);
        CHECK(map.reached() == 0);
        CHECK(std::isnan(map.out[0][0]));
    }
}

TEST_CASE("solve_batch: a flag set from another thread stops the pool between points", "[batch]") {
    const std::size_t n = 4000;  // seconds of work on 2 threads
    for (int workers : {1, 2}) {
        Map map(n);
        std::atomic<bool> cancel{false};
        BatchControl control;
        control.cancel = &cancel;
        std::thread canceller([&] {
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
            cancel.store(true);
        });
        CHECK_THROWS_AS(solve_batch(map.params(), SolveOptions{}, INDEX_ONLY, map.ptrs.data(), map.status.data(),
                                    workers, false, control),
                        Cancelled);
        canceller.join();
        CAPTURE(workers, map.reached());
        CHECK(map.reached() > 0);
        CHECK(map.reached() < n);
        for (std::size_t i = 0; i < n; ++i)
            if (map.status[i] == 99) CHECK(std::isnan(map.out[0][i]));  // never reached: NaN
    }
}

TEST_CASE("solve_batch: a poll asking to stop returns after the join, without Cancelled", "[batch]") {
    const std::size_t n = 4000;
    for (int workers : {1, 2}) {
        Map map(n);
        std::atomic<bool> cancel{false};
        int polls = 0;
        BatchControl control;
        control.cancel = &cancel;
        control.poll = [&polls] { return ++polls == 2; };  // the second slice, ~0.1 s
        control.poll_seconds = 0.05;
        solve_batch(map.params(), SolveOptions{}, INDEX_ONLY, map.ptrs.data(), map.status.data(), workers, false,
                    control);
        CAPTURE(workers, polls, map.reached());
        CHECK(polls == 2);
        CHECK(cancel.load());
        CHECK(map.reached() < n);
    }
}

TEST_CASE("solve_batch: bad_alloc or runtime_error in a point is rethrown in the caller", "[batch]") {
    const std::size_t n = 3000;
    for (int kind : {1, 2}) {
        for (int workers : {1, 2, 4}) {
            Map map(n);
            const FaultGuard fault(10, kind);
            CAPTURE(kind, workers);
            if (kind == 1)
                CHECK_THROWS_AS(solve_batch(map.params(), SolveOptions{}, INDEX_ONLY, map.ptrs.data(),
                                            map.status.data(), workers),
                                std::bad_alloc);
            else
                CHECK_THROWS_AS(solve_batch(map.params(), SolveOptions{}, INDEX_ONLY, map.ptrs.data(),
                                            map.status.data(), workers),
                                std::runtime_error);
            // The others stopped at their next point: far from the whole batch.
            CHECK(map.reached() < n / 2);
            CHECK(map.status[10] == 99);
        }
    }
    // With a poll the caller waits in slices: same outcome.
    Map map(n);
    const FaultGuard fault(3, 1);
    BatchControl control;
    control.poll = [] { return false; };
    CHECK_THROWS_AS(
        solve_batch(map.params(), SolveOptions{}, INDEX_ONLY, map.ptrs.data(), map.status.data(), 1, false, control),
        std::bad_alloc);
}
