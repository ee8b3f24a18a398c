// The bundled material scenes in all three light-sampling modes: bsdf, nee
// and mis estimate the same image (block Z-tests, as EstimatorsAgree does
// for the Cornell box), and on Veach's MIS scene mis has a lower error than
// both at equal spp: the textbook result, measured.
#include "accuracy_util.h"
#include "film/error_estimate.h"
#include "load/load_obj.h"
#include "test_util.h"

#include <gtest/gtest.h>

namespace pv::test {
namespace {

std::shared_ptr<const PreparedScene> bundled(const std::string& name) {
  return prepare_scene(load_obj(std::string(PATHVIEW_ASSETS_DIR) + "/" + name + "/" + name + ".obj"));
}

RenderResult render_mode(const std::shared_ptr<const PreparedScene>& scene, LightSampling mode, int w, int h, int spp,
                         uint64_t seed) {
  RenderSettings s;
  s.width = w;
  s.height = h;
  s.spp = spp;
  s.seed = seed;
  s.threads = 2;
  s.light_sampling = mode;
  // The block z-tests take each pixel's samples as independent draws (their
  // variance from the sample variance): independent numbers, as that model
  // needs; the samplers are compared by EstimatorsAgree and the furnaces.
  s.sampler = SamplerKind::independent;
  return render(scene, s, *scene->scene.camera);
}

// relMSE of a film's mean image against a reference film's (the bench's measure).
double relmse(const Film& f, const Film& ref) { return relmse_against(f.mean_image(), ref.mean_image()); }

TEST(MisScenes, VeachMisModesAgreeAndMisHasTheLowestError) {
  const auto scene = bundled("veach-mis");
  ASSERT_FALSE(scene->scene.features.only_lambert);
  // Agreement: a small image with many samples, 2 x 2 blocks (nee's sharp
  // highlight of the large light and bsdf's small lights are heavy-tailed).
  // Full sample counts under the sanitizers too: fewer cannot resolve these
  // heavy-tailed images.
  const int q = 1;
  const RenderResult mis = render_mode(scene, LightSampling::mis, 24, 16, 2048 / q, 1);
  const RenderResult nee = render_mode(scene, LightSampling::nee, 24, 16, 4096 / q, 2);
  const RenderResult bsdf = render_mode(scene, LightSampling::bsdf, 24, 16, 4096 / q, 3);
  for (const RenderResult* r : {&mis, &nee, &bsdf}) EXPECT_EQ(r->stats.nonfinite, 0u);
  {
    // nee's view of the large light in the sharpest plate is so heavy-tailed
    // that its estimated variance is far too small at any affordable spp
    // (at 32768 spp those blocks still differ by 20%, while the image means
    // agree to 0.01%): blocks noisier than 8% are left out.
    SCOPED_TRACE("mis vs nee");
    expect_dark_images_agree(mis.film, nee.film, 0.08);
  }
  {
    SCOPED_TRACE("mis vs bsdf");
    expect_dark_images_agree(mis.film, bsdf.film, 0.15);
  }
  // Equal spp, errors against an independent mis reference (32x the samples).
  const int w = 48, h = 32, spp = 32;
  const RenderResult ref = render_mode(scene, LightSampling::mis, w, h, 32 * spp / q, 4);
  double e[3];
  for (const LightSampling mode : {LightSampling::bsdf, LightSampling::nee, LightSampling::mis})
    e[int(mode)] = relmse(render_mode(scene, mode, w, h, spp, 10 + uint64_t(mode)).film, ref.film);
  const double e_bsdf = e[0], e_nee = e[1], e_mis = e[2];
  EXPECT_LT(e_mis, 0.7 * e_nee) << "mis " << e_mis << " nee " << e_nee << " bsdf " << e_bsdf;
  EXPECT_LT(e_mis, 0.7 * e_bsdf) << "mis " << e_mis << " nee " << e_nee << " bsdf " << e_bsdf;
}

TEST(MisScenes, CornellCausticsModesAgree) {
  const auto scene = bundled("cornell-caustics");
  const int w = 32, h = 32, spp = 1024;  // as above, in every build
  const RenderResult mis = render_mode(scene, LightSampling::mis, w, h, spp, 5);
  const RenderResult nee = render_mode(scene, LightSampling::nee, w, h, spp, 6);
  const RenderResult bsdf = render_mode(scene, LightSampling::bsdf, w, h, 2 * spp, 7);
  for (const RenderResult* r : {&mis, &nee, &bsdf}) EXPECT_EQ(r->stats.nonfinite, 0u);
  {
    SCOPED_TRACE("mis vs nee");
    expect_images_agree(mis.film, nee.film, 4, 0.05);
  }
  {
    SCOPED_TRACE("mis vs bsdf");
    expect_images_agree(mis.film, bsdf.film, 4, 0.05);
  }
}

}  // namespace
}  // namespace pv::test
