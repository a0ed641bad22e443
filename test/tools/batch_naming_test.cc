#include <facetrack/test/catch.h>  // First: see the header.

#include <string>
#include <vector>

#include <facetrack/tools/track/batch.h>

namespace {

std::vector<std::string> Names(const std::vector<std::string>& paths) {
  std::vector<facetrack::BatchInput> inputs;
  for (const std::string& p : paths) {
    facetrack::BatchInput in;
    in.input.path = p;
    inputs.push_back(in);
  }
  facetrack::NameOutputs(&inputs);
  std::vector<std::string> names;
  for (const auto& in : inputs) names.push_back(in.name);
  return names;
}

}  // namespace

TEST_CASE("Batch outputs are named after the inputs' file names, with folders only to tell them apart",
          "[tools][batch]") {
  CHECK(Names({"/study/s1/clip.mp4", "/study/s2/clip.mp4"}) == std::vector<std::string>{"s1__clip", "s2__clip"});
  CHECK(Names({"/study/a.mp4", "/study/b.avi"}) == std::vector<std::string>{"a", "b"});
  // The same stem twice in one folder: the second gets its extension.
  CHECK(Names({"/study/a.mp4", "/study/a.avi"}) == std::vector<std::string>{"a", "a_avi"});
  // Characters a shell or a CSV would trip on become '_'; a leading dot is kept visible.
  CHECK(Names({"/x/my clip, take 2.mp4", "/x/.hidden.mp4"}) ==
        std::vector<std::string>{"my_clip__take_2", "_.hidden"});
  // An input from another folder renames none of the others, unless it shares a name.
  CHECK(Names({"/study/s1/a.mp4", "/study/s1/b.mp4", "/elsewhere/c.mp4"}) == std::vector<std::string>{"a", "b", "c"});
  CHECK(Names({"/study/s1/a.mp4", "/study/s1/b.mp4", "/elsewhere/s1/b.mp4"}) ==
        std::vector<std::string>{"a", "study__s1__b", "elsewhere__s1__b"});
  // A folder of images is named after the folder.
  facetrack::BatchInput images;
  images.input.kind = facetrack::InputSpec::Kind::kImages;
  images.input.path = "/study/frames/";
  std::vector<facetrack::BatchInput> inputs = {images};
  facetrack::NameOutputs(&inputs);
  CHECK(inputs[0].name == "frames");
}

TEST_CASE("A shard is K/N with K from 0 below N", "[tools][batch]") {
  int k = -1, n = -1;
  std::string error;
  CHECK(facetrack::ParseShard("0/1", &k, &n, &error));
  CHECK((k == 0 && n == 1));
  CHECK(facetrack::ParseShard("15/16", &k, &n, &error));
  CHECK((k == 15 && n == 16));
  for (const char* bad : {"3/2", "1/0", "-1/4", "a/b", "2", "1/2/3", "", "1234567/9999999"}) {
    INFO(bad);
    CHECK_FALSE(facetrack::ParseShard(bad, &k, &n, &error));
    CHECK(error.find("--shard=") == 0);
  }
}
