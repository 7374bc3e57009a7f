#include "config/expression.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>

namespace alignd::config {

struct Expression::Term {
    enum class Op { number, reference, add, sub, mul, div, pow, neg, call };
    Op op = Op::number;
    double number = 0;
    std::string name;  // reference or function name
    std::vector<std::shared_ptr<const Term>> args;
};

namespace {

using TermPtr = std::shared_ptr<const Expression::Term>;
using Op = Expression::Term::Op;

struct Function {
    std::string_view name;
    std::size_t arity;
};
constexpr Function functions[] = {{"log", 1}, {"log10", 1}, {"exp", 1}, {"sqrt", 1},
                                  {"abs", 1}, {"min", 2},   {"max", 2}};

// Recursive descent over: expr = term {(+|-) term}; term = unary {(*|/) unary};
// unary = - unary | power; power = primary [^ unary]; primary = number | name [( args )] | ( expr ).
class Parser {
public:
    explicit Parser(std::string_view text) : s_(text) {}

    TermPtr parse_all(std::vector<std::string>& references) {
        refs_ = &references;
        skip();
        if (i_ == s_.size()) throw ExpressionError(0, "the expression is empty");
        TermPtr t = expr();
        skip();
        if (i_ != s_.size())
            throw ExpressionError(i_,
                                  "unexpected '" + std::string(1, s_[i_]) + "' after a complete expression");
        return t;
    }

private:
    std::string_view s_;
    std::size_t i_ = 0;
    std::vector<std::string>* refs_ = nullptr;

    void skip() {
        while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
    }
    bool eat(char c) {
        skip();
        if (i_ < s_.size() && s_[i_] == c) {
            ++i_;
            return true;
        }
        return false;
    }
    static TermPtr make(Op op, std::vector<TermPtr> args) {
        auto t = std::make_shared<Expression::Term>();
        t->op = op;
        t->args = std::move(args);
        return t;
    }
    TermPtr expr() {
        TermPtr left = term();
        for (;;) {
            if (eat('+'))
                left = make(Op::add, {left, term()});
            else if (eat('-'))
                left = make(Op::sub, {left, term()});
            else
                return left;
        }
    }
    TermPtr term() {
        TermPtr left = unary();
        for (;;) {
            if (eat('*'))
                left = make(Op::mul, {left, unary()});
            else if (eat('/'))
                left = make(Op::div, {left, unary()});
            else
                return left;
        }
    }
    TermPtr unary() {
        if (eat('-')) return make(Op::neg, {unary()});
        if (eat('+')) return unary();
        return power();
    }
    TermPtr power() {
        TermPtr base = primary();
        if (eat('^')) return make(Op::pow, {base, unary()});
        return base;
    }
    static bool name_start(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
    static bool name_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

    TermPtr primary() {
        skip();
        if (i_ == s_.size()) throw ExpressionError(i_, "the expression ends where a value was expected");
        const char c = s_[i_];
        if (c == '(') {
            ++i_;
            TermPtr inner = expr();
            if (!eat(')')) throw ExpressionError(i_, "missing ')'");
            return inner;
        }
        if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
            const std::string rest(s_.substr(i_));
            char* end = nullptr;
            const double v = std::strtod(rest.c_str(), &end);
            if (end == rest.c_str())
                throw ExpressionError(i_, "'" + std::string(1, c) + "' does not start a number");
            i_ += static_cast<std::size_t>(end - rest.c_str());
            auto t = std::make_shared<Expression::Term>();
            t->number = v;
            return t;
        }
        if (!name_start(c))
            throw ExpressionError(i_, "unexpected '" + std::string(1, c) + "' where a value was expected");
        const std::size_t start = i_;
        while (i_ < s_.size() && name_char(s_[i_])) ++i_;
        std::string name(s_.substr(start, i_ - start));
        skip();
        if (i_ < s_.size() && s_[i_] == '(') {
            const auto f = std::find_if(std::begin(functions), std::end(functions),
                                        [&](const Function& fn) { return fn.name == name; });
            if (f == std::end(functions))
                throw ExpressionError(start, "unknown function '" + name +
                                                 "'; the functions are log, log10, exp, sqrt, abs, min, max");
            ++i_;
            std::vector<TermPtr> args{expr()};
            while (eat(',')) args.push_back(expr());
            if (!eat(')')) throw ExpressionError(i_, "missing ')' after the arguments of " + name);
            if (args.size() != f->arity)
                throw ExpressionError(start, name + " takes " + std::to_string(f->arity) + " argument" +
                                                 (f->arity == 1 ? "" : "s") + ", not " +
                                                 std::to_string(args.size()));
            auto t = std::make_shared<Expression::Term>();
            t->op = Op::call;
            t->name = name;
            t->args = std::move(args);
            return t;
        }
        if (i_ < s_.size() && s_[i_] == '.') {
            ++i_;
            const std::size_t field = i_;
            while (i_ < s_.size() && name_char(s_[i_])) ++i_;
            if (field == i_ || !name_start(s_[field]))
                throw ExpressionError(
                    field, "expected an output name after '" + name + ".', like " + name + ".flux");
            name += "." + std::string(s_.substr(field, i_ - field));
        }
        if (std::find(refs_->begin(), refs_->end(), name) == refs_->end()) refs_->push_back(name);
        auto t = std::make_shared<Expression::Term>();
        t->op = Op::reference;
        t->name = std::move(name);
        return t;
    }
};

double eval(const Expression::Term& t, const std::function<double(const std::string&)>& value_of) {
    auto arg = [&](std::size_t k) { return eval(*t.args[k], value_of); };
    switch (t.op) {
        case Op::number:
            return t.number;
        case Op::reference:
            return value_of(t.name);
        case Op::add:
            return arg(0) + arg(1);
        case Op::sub:
            return arg(0) - arg(1);
        case Op::mul:
            return arg(0) * arg(1);
        case Op::div:
            return arg(0) / arg(1);
        case Op::pow:
            return std::pow(arg(0), arg(1));
        case Op::neg:
            return -arg(0);
        case Op::call:
            if (t.name == "log") return std::log(arg(0));
            if (t.name == "log10") return std::log10(arg(0));
            if (t.name == "exp") return std::exp(arg(0));
            if (t.name == "sqrt") return std::sqrt(arg(0));
            if (t.name == "abs") return std::abs(arg(0));
            if (t.name == "min") return std::min(arg(0), arg(1));
            return std::max(arg(0), arg(1));
    }
    return std::nan("");
}

}  // namespace

Expression Expression::parse(std::string_view text) {
    Expression e;
    e.text_ = std::string(text);
    e.root_ = Parser(text).parse_all(e.references_);
    return e;
}

bool Expression::is_reference() const {
    return root_ && root_->op == Op::reference;
}

double Expression::evaluate(const std::function<double(const std::string&)>& value_of) const {
    if (!root_) throw InvalidInput("evaluating an empty expression");
    return eval(*root_, value_of);
}

}  // namespace alignd::config
