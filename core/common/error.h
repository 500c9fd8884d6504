#pragma once
// One exception hierarchy for the whole project (set-up paths throw; real-time paths return
// status codes instead). Catch pelletcell::Error to handle anything we raise on purpose.
#include <stdexcept>
#include <string>

namespace pelletcell {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A configuration file or value is wrong. The message names file, line and key path.
class ConfigError : public Error {
 public:
  using Error::Error;
};

// Bad geometric input: a matrix that is not a rigid transform, an interpolation out of range.
class GeometryError : public Error {
 public:
  using Error::Error;
};

// A file could not be read or written, or its content is malformed (message has line/offset).
class FileFormatError : public Error {
 public:
  using Error::Error;
};

// A device protocol was violated (telegram, register, profile buffer).
class ProtocolError : public Error {
 public:
  using Error::Error;
};

// A device is unreachable, timed out or reported a fault.
class DeviceError : public Error {
 public:
  using Error::Error;
};

// A motion was stopped on request (operator stop, a fault elsewhere) before it reached its goal;
// the robot decelerated within its limits and stands where it stopped.
class MotionInterrupted : public DeviceError {
 public:
  using DeviceError::DeviceError;
};

// A requested motion or action is outside the configured limits; refused, never clipped.
class LimitError : public Error {
 public:
  using Error::Error;
};

}  // namespace pelletcell
