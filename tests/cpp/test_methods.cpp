// methods.hpp and status.hpp: the name table round trip, rejection of unknown names
// with the valid list, and the status messages.
#include <catch2/catch.hpp>

#include <cstring>
#include <set>
#include <stdexcept>
#include <string>

#include "drumseg/methods.hpp"
#include "drumseg/status.hpp"

using namespace drumseg;

TEST_CASE("method_from_name accepts every documented name", "[methods]") {
    CHECK(method_from_name("auto") == Method::automatic);
    CHECK(method_from_name("closed-form") == Method::closed_form);
    const std::pair<const char*, Method> steppers[] = {{"rk8pd", Method::rk8pd},   {"rkck", Method::rkck},
                                                       {"rkf45", Method::rkf45},   {"rk4imp", Method::rk4imp},
                                                       {"msbdf", Method::msbdf}};
    for (const auto& e : steppers) {
        CAPTURE(e.first);
        CHECK(method_from_name(e.first) == e.second);
        CHECK(method_from_name(std::string("ode-") + e.first) == e.second);
        CHECK(method_name(e.second) == std::string("ode-") + e.first);
    }
    CHECK(method_name(Method::closed_form) == "closed-form");
    CHECK(method_name(Method::automatic) == "auto");
    // Round trip through the reported name.
    for (Method m : {Method::automatic, Method::closed_form, Method::rk8pd, Method::rkck, Method::rkf45,
                     Method::rk4imp, Method::msbdf})
        CHECK(method_from_name(method_name(m)) == m);
}

TEST_CASE("method_from_name rejects unknown names and lists the valid ones", "[methods]") {
    for (const char* bad : {"", "ode-", "rk45", "RK8PD", "bsimp", "ode-bsimp", "closed_form", " rk8pd", "rk8pd "}) {
        CAPTURE(bad);
        CHECK_THROWS_AS(method_from_name(bad), std::invalid_argument);
    }
    try {
        method_from_name("euler");
        FAIL("no exception");
    } catch (const std::invalid_argument& e) {
        const std::string msg = e.what();
        CAPTURE(msg);
        for (const char* name : {"auto", "closed-form", "rk8pd", "rkck", "rkf45", "rk4imp", "msbdf", "euler"})
            CHECK(msg.find(name) != std::string::npos);
    }
}

TEST_CASE("is_implicit marks the steppers that use the Jacobian", "[methods]") {
    CHECK(is_implicit(Method::rk4imp));
    CHECK(is_implicit(Method::msbdf));
    CHECK_FALSE(is_implicit(Method::rk8pd));
    CHECK_FALSE(is_implicit(Method::rkck));
    CHECK_FALSE(is_implicit(Method::rkf45));
    CHECK_FALSE(is_implicit(Method::closed_form));
}

TEST_CASE("status codes: success sign convention and one distinct message each", "[methods]") {
    const int codes[] = {STATUS_OK, STATUS_CLOSURE_BREAKS, STATUS_NMAX, STATUS_HMIN, STATUS_ODE_FAILED,
                         STATUS_SHOOTING_FAILED, STATUS_QUADRATURE_FAILED, STATUS_VELOCITY_FAILED};
    std::set<std::string> seen;
    for (int c : codes) {
        CAPTURE(c);
        REQUIRE(status_message(c) != nullptr);
        CHECK(std::strlen(status_message(c)) > 0);
        CHECK(std::string(status_message(c)) != status_message(12345));
        seen.insert(status_message(c));
        CHECK(status_success(c) == (c >= 0));
    }
    CHECK(seen.size() == sizeof(codes) / sizeof(codes[0]));
    CHECK(status_success(STATUS_CLOSURE_BREAKS));  // a model limit, reported with NaN, not a failure
    CHECK_FALSE(status_success(STATUS_NMAX));
}
