#pragma once

#include <istream>
#include <string>

#include <facetrack/core/candide_model.h>

namespace facetrack {

// Reads a CANDIDE .wfm model (format in docs/conventions.md): the sections
// VERTEX LIST, FACE LIST, ANIMATION UNITS LIST, SHAPE UNITS LIST, ANIMATION
// PARAMETERS, SHAPE PARAMETERS, TEXTURE and GLOBAL MOTION, in that order, then
// "# END OF FILE". On malformed input returns false and sets *error to
// "<source_name>:<line>: <what is wrong>"; *model is then unspecified. Never
// aborts on any input.
bool ParseWfm(std::istream& in, const std::string& source_name, CandideModel* model, std::string* error);

// Opens path and parses it as above; an unreadable file is an error naming it.
bool LoadWfm(const std::string& path, CandideModel* model, std::string* error);

}  // namespace facetrack
