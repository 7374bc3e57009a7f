// Errors carry context: which DOF, which PV, which YAML line. Thrown where the problem is found,
// caught only at boundaries (a subcommand, the daemon's run loop, a CA callback trampoline).
#pragma once

#include <stdexcept>
#include <string>

namespace alignd {

// Base of every error the project throws on purpose. `what()` is a sentence an operator can act on.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Numerical failure (a Cholesky that no jitter rescues, a NaN where none may be).
class NumericalError : public Error {
public:
    using Error::Error;
};

// Input that is wrong: a NaN observation, a point outside the bounds, a bad option.
class InvalidInput : public Error {
public:
    using Error::Error;
};

}  // namespace alignd
