// Every KernelDesc is checked against its shader's interface, reflected from the SPIR-V at build
// time (gpu/kernel.hpp: Kernel): each mismatch is a GpuError naming the shader and the binding.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "gpu/context.hpp"
#include "gpu/device_info.hpp"
#include "gpu/error.hpp"
#include "gpu/kernel.hpp"
#include "gpu/shaders/test_shaders.hpp"
#include "shaders/embedded.hpp"
#include "support/gpu_test.hpp"

namespace thermomap::gpu {
namespace {

const shaders::Shader& productShader(std::string_view name) {
  const shaders::Shader* s = shaders::find(shaders::embedded(), name);
  if (!s) throw std::runtime_error("no product shader " + std::string(name));
  return *s;
}

// The desc the shader's own table implies: what every hand-written desc must agree with. A
// number the shader skips is a Read (the desc lists bindings 0..n-1).
KernelDesc descFor(const shaders::Shader& shader) {
  KernelDesc d{std::string(shader.name), {}, shader.pushConstantBytes, shader.localSize ? shader.localSize : 64, {}};
  for (const shaders::Binding& b : shader.bindings) {
    EXPECT_GE(b.binding, d.bindings.size()) << shader.name << ": the bindings are not in ascending order";
    d.bindings.resize(b.binding, Access::Read);
    if (b.descriptor == shaders::Descriptor::UniformTexelBuffer)
      d.bindings.push_back(Access::ReadTexels);
    else
      d.bindings.push_back(b.readOnly ? Access::Read : b.writeOnly ? Access::Write : Access::ReadWrite);
  }
  return d;
}

class KernelReflectionTest : public test::GpuTest {
 protected:
  void SetUp() override { addShaderLibrary(context(), shaders::testShaders()); }

  // The message of the GpuError that building `desc` throws.
  std::string errorOf(const KernelDesc& desc) {
    try {
      Kernel k(context(), desc);
    } catch (const GpuError& e) {
      return e.what();
    }
    ADD_FAILURE() << "kernel '" << desc.shader << "': the mismatched desc was accepted";
    return {};
  }
};

TEST_F(KernelReflectionTest, AWrongAccessTypeNamesTheShaderAndTheBinding) {
  KernelDesc d = descFor(productShader("voxel_merge_32"));
  d.bindings[3] = Access::ReadTexels;
  EXPECT_EQ(errorOf(d),
            "kernel 'voxel_merge_32': binding 3 is a storage buffer in the shader, the KernelDesc says ReadTexels");
  d = descFor(productShader("fusion_visible"));
  d.bindings[1] = Access::Read;
  EXPECT_EQ(errorOf(d),
            "kernel 'fusion_visible': binding 1 is a uniform texel buffer in the shader, the KernelDesc says Read");
}

TEST_F(KernelReflectionTest, ABindingTheDescLacksIsAnError) {
  KernelDesc d = descFor(productShader("voxel_merge_32"));
  d.bindings.pop_back();  // 13, the evicted voxels
  EXPECT_EQ(errorOf(d),
            "kernel 'voxel_merge_32': binding 13 is a storage buffer in the shader, the KernelDesc has 13 bindings");
}

TEST_F(KernelReflectionTest, ABindingTheShaderLacksIsAnError) {
  KernelDesc d = descFor(productShader("voxel_merge_32"));
  d.bindings.push_back(Access::Read);
  EXPECT_EQ(errorOf(d), "kernel 'voxel_merge_32': binding 14 is not in the shader, the KernelDesc says Read");
}

TEST_F(KernelReflectionTest, ANumberTheShaderSkipsIsARead) {
  // voxel_centres: its own bindings 0..2, voxel_table.glsl's 6..12.
  KernelDesc d = descFor(productShader("voxel_centres"));
  ASSERT_EQ(d.bindings.size(), 13u);
  ASSERT_EQ(d.bindings[4], Access::Read);
  EXPECT_NO_THROW(Kernel(context(), d));
  d.bindings[4] = Access::ReadWrite;  // would order writes to a buffer the shader never sees
  EXPECT_EQ(errorOf(d), "kernel 'voxel_centres': binding 4 is not in the shader, the KernelDesc says ReadWrite");
}

TEST_F(KernelReflectionTest, AccessesAgainstTheShadersQualifiersAreErrors) {
  KernelDesc d = descFor(*shaders::find(shaders::testShaders(), "test_scale"));
  d.bindings = {Access::Read, Access::Read};  // dst is writeonly: the Stream would miss its write
  EXPECT_EQ(errorOf(d), "kernel 'test_scale': binding 1 is writeonly in the shader, the KernelDesc says Read");
  d.bindings = {Access::Write, Access::Write};
  EXPECT_EQ(errorOf(d), "kernel 'test_scale': binding 0 is readonly in the shader, the KernelDesc says Write");
  d.bindings = {Access::ReadWrite, Access::ReadWrite};  // more barriers than needed, never fewer
  EXPECT_NO_THROW(Kernel(context(), d));
}

TEST_F(KernelReflectionTest, PushConstantsMatchTheShadersBlock) {
  // test_fill_index: { uint count; float scale, offset; } = 12 bytes, 4-byte aligned.
  KernelDesc d = descFor(*shaders::find(shaders::testShaders(), "test_fill_index"));
  ASSERT_EQ(d.pushConstantBytes, 12u);
  d.pushConstantBytes = 8;
  EXPECT_EQ(errorOf(d), "kernel 'test_fill_index': the shader's push constants are 12 bytes, the KernelDesc says 8");
  d.pushConstantBytes = 16;
  EXPECT_EQ(errorOf(d), "kernel 'test_fill_index': the shader's push constants are 12 bytes, the KernelDesc says 16");
  d.pushConstantBytes = 0;
  EXPECT_EQ(errorOf(d), "kernel 'test_fill_index': the shader's push constants are 12 bytes, the KernelDesc says 0");

  // voxel_outside: a vec4 first, the last member ending at 24: a host mirror may pad to 32.
  const shaders::Shader& outside = productShader("voxel_outside");
  ASSERT_EQ(outside.pushConstantBytes, 24u);
  ASSERT_EQ(outside.pushConstantAlignment, 16u);
  d = descFor(outside);
  d.pushConstantBytes = 32;
  EXPECT_NO_THROW(Kernel(context(), d));
  d.pushConstantBytes = 36;
  EXPECT_EQ(errorOf(d),
            "kernel 'voxel_outside': the shader's push constants are 24 bytes (32 padded), the KernelDesc says 36");

  d = descFor(productShader("splat_resolve"));
  ASSERT_EQ(d.pushConstantBytes, 0u);
  d.pushConstantBytes = 4;
  EXPECT_EQ(errorOf(d), "kernel 'splat_resolve': the shader has no push constants, the KernelDesc says 4");
}

TEST_F(KernelReflectionTest, AFixedWorkGroupSizeIsTheDescs) {
  KernelDesc d = descFor(productShader("fusion_threshold"));
  ASSERT_EQ(d.localSize, 1u);  // layout(local_size_x = 1)
  d.localSize = 64;
  EXPECT_EQ(errorOf(d), "kernel 'fusion_threshold': the shader fixes its work-group size at 1, the KernelDesc says 64");
}

// The tables are whole: each shader's own desc builds, under the validation layer, which checks
// the pipeline layout against the SPIR-V independently of the build-time reflection.
TEST_F(KernelReflectionTest, EveryShaderHasAReflectionTableThatTheDriverAccepts) {
  const DeviceFeatures& f = context().device().features;
  std::size_t checked = 0;
  for (const shaders::Library* library : {&shaders::embedded(), &shaders::testShaders()}) {
    ASSERT_FALSE(library->shaders.empty());
    for (const shaders::Shader* s : library->shaders) {
      SCOPED_TRACE(std::string(s->name));
      EXPECT_FALSE(s->bindings.empty());
      EXPECT_EQ(s->pushConstantBytes % 4, 0u);
      EXPECT_GE(s->pushConstantAlignment, 4u);
      // The variants for optional features build only where the device has them.
      if (s->name.find("int64") != std::string_view::npos && !f.bufferInt64Atomics) continue;
      if (s->name.ends_with("_subgroup") && !(f.subgroupShuffle && f.subgroupArithmetic)) continue;
      EXPECT_NO_THROW(Kernel(context(), descFor(*s)));
      ++checked;
    }
  }
  EXPECT_GT(checked, 2u);
}

TEST_F(KernelReflectionTest, ShaderLibrariesAreRegisteredOnceAndNamesStayUnique) {
  addShaderLibrary(context(), shaders::testShaders());  // again: no change
  addShaderLibrary(context(), shaders::embedded());     // always there
  const shaders::Shader* clash[] = {&productShader("voxel_merge_32")};
  const shaders::Library twice{clash};
  try {
    addShaderLibrary(context(), twice);
    FAIL() << "a second shader of one name was registered";
  } catch (const GpuError& e) {
    EXPECT_EQ(std::string(e.what()), "shader library: a shader named 'voxel_merge_32' is already known");
  }
}

// The test kernels are not in the product: a context finds them only once their library is added.
TEST(ShaderLibraries, TestKernelsAreFoundOnlyWhereTheirLibraryIsAdded) {
  EXPECT_EQ(shaders::find(shaders::embedded(), "test_fill_index"), nullptr);
  ASSERT_NE(shaders::find(shaders::testShaders(), "test_fill_index"), nullptr);
  Context context(test::validatedOptions());
  const KernelDesc fill = descFor(*shaders::find(shaders::testShaders(), "test_fill_index"));
  try {
    Kernel k(context, fill);
    FAIL() << "a test kernel was found without its library";
  } catch (const GpuError& e) {
    EXPECT_NE(std::string(e.what()).find("no shader named 'test_fill_index'"), std::string::npos) << e.what();
  }
  addShaderLibrary(context, shaders::testShaders());
  EXPECT_NO_THROW(Kernel(context, fill));
  test::expectNoValidationMessages(context);
}

}  // namespace
}  // namespace thermomap::gpu
