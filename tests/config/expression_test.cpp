#include <catch2/catch.hpp>

#include <cmath>
#include <map>

#include "config/expression.h"

using alignd::config::Expression;
using alignd::config::ExpressionError;

namespace {

double eval(const std::string& text, const std::map<std::string, double>& values) {
    return Expression::parse(text).evaluate([&](const std::string& name) { return values.at(name); });
}

}  // namespace

TEST_CASE("Expressions follow arithmetic precedence: unary minus, power, products, sums") {
    CHECK(eval("1 + 2 * 3", {}) == 7);
    CHECK(eval("(1 + 2) * 3", {}) == 9);
    CHECK(eval("2 ^ 3 ^ 2", {}) == 512);  // right-associative
    CHECK(eval("-2 ^ 2", {}) == -4);
    CHECK(eval("8 / 4 / 2", {}) == 1);
    CHECK(eval("1e3 - .5", {}) == 999.5);
}

TEST_CASE("Expressions refer to camera outputs and scalar detectors and call functions") {
    const std::map<std::string, double> v{
        {"cam.flux", 1000.0}, {"i0", 10.0}, {"cam.sigma_x", 3.0}, {"cam.sigma_y", 4.0}};
    CHECK(eval("cam.flux / i0", v) == 100);
    CHECK(eval("log10(cam.flux)", v) == Approx(3));
    CHECK(eval("sqrt(cam.sigma_x^2 + cam.sigma_y^2)", v) == Approx(5));
    CHECK(eval("max(cam.sigma_x, cam.sigma_y) / min(cam.sigma_x, cam.sigma_y)", v) == Approx(4.0 / 3.0));
    CHECK(eval("exp(log(i0)) + abs(-1)", v) == Approx(11));
    const Expression e = Expression::parse("cam.flux * i0 - cam.flux");
    CHECK(e.references() == std::vector<std::string>{"cam.flux", "i0"});
    CHECK_FALSE(e.is_reference());
    CHECK(Expression::parse(" cam.flux ").is_reference());
}

TEST_CASE("An expression error names the offending character") {
    auto offset_of = [](const std::string& text) -> long {
        try {
            Expression::parse(text);
        } catch (const ExpressionError& e) {
            return static_cast<long>(e.offset());
        }
        return -1;
    };
    CHECK(offset_of("cam.flux +") == 10);
    CHECK(offset_of("(cam.flux") == 9);
    CHECK(offset_of("cam.flux ) ") == 9);
    CHECK(offset_of("ln(cam.flux)") == 0);
    CHECK(offset_of("min(cam.flux)") == 0);
    CHECK(offset_of("cam. flux") == 4);
    CHECK(offset_of("cam.flux # 2") == 9);
    CHECK(offset_of("") == 0);
    CHECK_THROWS_WITH(Expression::parse("min(1)"), "min takes 2 arguments, not 1");
}

TEST_CASE("Evaluation keeps IEEE semantics for log of a non-positive value") {
    CHECK(std::isnan(eval("log(x)", {{"x", -1.0}})));
    CHECK(std::isinf(eval("1 / x", {{"x", 0.0}})));
}
