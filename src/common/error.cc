#include "common/error.h"

namespace semloc {

void ThrowInput(std::string message) { throw Error(Error::Kind::kInput, std::move(message)); }
void ThrowRuntime(std::string message) { throw Error(Error::Kind::kRuntime, std::move(message)); }
void ThrowLimit(std::string message) { throw Error(Error::Kind::kLimit, std::move(message)); }

}  // namespace semloc
