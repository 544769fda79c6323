#pragma once
// Elevation (x-z) picture of a rigid-block equilibrium: blocks, interfaces coloured by state
// (hinge red, sliding orange, other grey), centres of pressure joined (the thrust line).
#include <string>

#include "verify/rbe.h"

namespace masonry::verify {

std::string rbe_svg(const gen::BlockAssembly& a, const std::vector<Interface>& interfaces, const RbeResult& r,
                    const std::string& title);

}  // namespace masonry::verify
