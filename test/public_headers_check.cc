// Compiled with the tests: the library's public face (the Pipeline, the
// stages' options and results) reaches an embedder without Ceres's headers,
// which only the trackers' sources and the cost functors include.
#include <facetrack/trackers/pipeline.h>

#ifdef CERES_PUBLIC_CERES_H_
#error "trackers/pipeline.h pulls in Ceres"
#endif
#ifdef CERES_PUBLIC_JET_H_
#error "trackers/pipeline.h pulls in Ceres's Jet"
#endif
