// Writes a small deep scanline EXR with an idManifest attribute through OpenEXR's own
// IDManifest (the reference encoder of the format), for tests/id_manifest.rs: two channel
// groups, `id` (components model and material, MurmurHash3_32 ids OpenEXR computes) and
// `particleid` (one component, ids given, hash "none"). Prints every entry it wrote as
// `CHANNEL<TAB>ID<TAB>NAMES` (the names joined by ','), then every pixel's ids as
// `PIXEL<TAB>X<TAB>Y<TAB>ID<TAB>PARTICLEID` per sample.
//
// usage: id_manifest_writer OUT.exr
#include <ImfChannelList.h>
#include <ImfDeepFrameBuffer.h>
#include <ImfDeepScanLineOutputFile.h>
#include <ImfHeader.h>
#include <ImfIDManifest.h>
#include <ImfIDManifestAttribute.h>
#include <ImfPartType.h>

#include <cstdint>
#include <iostream>
#include <string>
#include <vector>

namespace Imf = OPENEXR_IMF_NAMESPACE;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: id_manifest_writer OUT.exr\n";
    return 2;
  }
  Imf::IDManifest manifest;
  Imf::IDManifest::ChannelGroupManifest& objects = manifest.add("id");
  objects.setComponents({"model", "material"});
  objects.setHashScheme(Imf::IDManifest::MURMURHASH3_32);
  objects.setEncodingScheme(Imf::IDManifest::ID_SCHEME);
  objects.setLifetime(Imf::IDManifest::LIFETIME_SHOT);
  const std::vector<std::vector<std::string>> names = {
      {"/set/chair_left", "wood"}, {"/set/chair_right", "wood"},
      {"/set/table", "glass"},     {"/characters/hero", "skin"},
      {"/characters/hero/cape", "cloth"}};
  std::vector<uint32_t> object_ids;
  for (const auto& n : names) object_ids.push_back(uint32_t(objects.insert(n)));

  Imf::IDManifest::ChannelGroupManifest& particles = manifest.add("particleid");
  particles.setComponent("emitter");
  particles.setHashScheme(Imf::IDManifest::NOTHASHED);
  particles.setEncodingScheme(Imf::IDManifest::ID_SCHEME);
  const std::vector<std::pair<uint64_t, std::string>> emitters = {
      {7, "sparks"}, {300, "smoke"}, {70000, "dust"}};
  for (const auto& e : emitters) particles.insert(e.first, e.second);

  for (size_t g = 0; g < manifest.size(); ++g) {
    const Imf::IDManifest::ChannelGroupManifest& group = manifest[g];
    const std::string channel = *group.getChannels().begin();
    for (auto it = group.begin(); it != group.end(); ++it) {
      std::string text;
      for (size_t k = 0; k < it.text().size(); ++k) text += (k ? "," : "") + it.text()[k];
      std::cout << channel << '\t' << it.id() << '\t' << text << '\n';
    }
  }

  // 4 x 2 pixels, each of one or two point samples, ids cycling through both groups.
  const int width = 4, height = 2;
  Imf::Header header(width, height);
  header.setType(Imf::DEEPSCANLINE);
  header.compression() = Imf::ZIPS_COMPRESSION;
  header.insert("idManifest", Imf::IDManifestAttribute(Imf::CompressedIDManifest(manifest)));
  for (const char* c : {"Z", "A", "R", "G", "B"}) header.channels().insert(c, Imf::Channel(Imf::FLOAT));
  header.channels().insert("id", Imf::Channel(Imf::UINT));
  header.channels().insert("particleid", Imf::Channel(Imf::UINT));

  std::vector<unsigned int> counts(width * height);
  std::vector<std::vector<float>> z(width * height), a(width * height), rgb(width * height);
  std::vector<std::vector<unsigned int>> id(width * height), pid(width * height);
  int k = 0;
  for (int p = 0; p < width * height; ++p) {
    counts[p] = 1 + p % 2;
    for (unsigned s = 0; s < counts[p]; ++s, ++k) {
      z[p].push_back(1.0f + float(s) + 0.25f * float(p));
      a[p].push_back(0.5f);
      rgb[p].push_back(0.1f * float(1 + k % 5));
      id[p].push_back(object_ids[k % object_ids.size()]);
      pid[p].push_back(uint32_t(emitters[k % emitters.size()].first));
      std::cout << "PIXEL\t" << p % width << '\t' << p / width << '\t' << id[p].back() << '\t'
                << pid[p].back() << '\n';
    }
  }
  std::vector<float*> pz, pa, prgb;
  std::vector<unsigned int*> pi, pp;
  for (int p = 0; p < width * height; ++p) {
    pz.push_back(z[p].data());
    pa.push_back(a[p].data());
    prgb.push_back(rgb[p].data());
    pi.push_back(id[p].data());
    pp.push_back(pid[p].data());
  }
  Imf::DeepFrameBuffer fb;
  fb.insertSampleCountSlice(Imf::Slice(Imf::UINT, reinterpret_cast<char*>(counts.data()),
                                       sizeof(unsigned int), sizeof(unsigned int) * width));
  const auto deep = [&](Imf::PixelType t, void* ptrs, size_t sample) {
    return Imf::DeepSlice(t, static_cast<char*>(ptrs), sizeof(void*), sizeof(void*) * width,
                          sample);
  };
  fb.insert("Z", deep(Imf::FLOAT, pz.data(), sizeof(float)));
  fb.insert("A", deep(Imf::FLOAT, pa.data(), sizeof(float)));
  for (const char* c : {"R", "G", "B"}) fb.insert(c, deep(Imf::FLOAT, prgb.data(), sizeof(float)));
  fb.insert("id", deep(Imf::UINT, pi.data(), sizeof(unsigned int)));
  fb.insert("particleid", deep(Imf::UINT, pp.data(), sizeof(unsigned int)));
  Imf::DeepScanLineOutputFile out(argv[1], header);
  out.setFrameBuffer(fb);
  out.writePixels(height);
  return 0;
}
