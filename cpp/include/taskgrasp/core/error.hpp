// Typed errors of the taskgrasp core. Every bad input is reported by one of these, with a
// message that says what was wrong and what is accepted; the bindings map each class to a
// Python exception (InvalidInput and its subclasses derive from ValueError there).
#pragma once

#include <stdexcept>
#include <string>

namespace taskgrasp {

/// Base of every error thrown by the taskgrasp core.
class Error : public std::runtime_error {
   public:
    using std::runtime_error::runtime_error;
};

/// The caller passed a value outside what is accepted (NaN point, empty cloud, bad pose, ...).
class InvalidInput : public Error {
   public:
    using Error::Error;
};

/// A name (scene, object, grasp type, ...) that is not known; the message lists the known ones.
class UnknownName : public InvalidInput {
   public:
    using InvalidInput::InvalidInput;
};

/// A file exists but its content is not of the expected format.
class MalformedFile : public InvalidInput {
   public:
    using InvalidInput::InvalidInput;
};

/// A request would exceed a configured resource bound (memory of a grid, ray count, ...).
class ResourceLimit : public InvalidInput {
   public:
    using InvalidInput::InvalidInput;
};

/// A file could not be opened, read or written.
class IoError : public Error {
   public:
    using Error::Error;
};

}  // namespace taskgrasp
