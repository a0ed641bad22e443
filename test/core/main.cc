#define CATCH_CONFIG_MAIN
#include <facetrack/test/catch.h>
