// Arithmetic of measured outputs, as an objective's `from:` writes it: "cam.flux / i0",
// "log(cam.flux) - 0.5 * (cam.sigma_x + cam.sigma_y)". Numbers, + - * / ^, unary minus,
// parentheses, functions log, log10, exp, sqrt, abs, min, max, and references: a bare name
// (a scalar detector or another objective) or detector.output (a camera's beam statistic).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"

namespace alignd::config {

class ExpressionError : public Error {
public:
    ExpressionError(std::size_t offset, const std::string& message) : Error(message), offset_(offset) {}
    std::size_t offset() const { return offset_; }  // 0-based character offset in the text

private:
    std::size_t offset_;
};

class Expression {
public:
    struct Term;
    Expression() = default;
    // Throws ExpressionError at the offending character.
    static Expression parse(std::string_view text);

    const std::string& text() const { return text_; }
    // Every reference, in order of first appearance, without repetition.
    const std::vector<std::string>& references() const { return references_; }
    // True when the whole expression is one reference ("cam.flux"), the common case.
    bool is_reference() const;
    // Evaluates with `value_of` answering each reference. IEEE semantics: log of a negative
    // number is NaN, division by zero is infinite; callers decide what a non-finite value means.
    double evaluate(const std::function<double(const std::string&)>& value_of) const;

private:
    std::string text_;
    std::shared_ptr<const Term> root_;
    std::vector<std::string> references_;
};

}  // namespace alignd::config
