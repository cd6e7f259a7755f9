#include "gpu/context.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <sstream>

#include "context_impl.hpp"
#include "core/error.hpp"
#include "vk_check.hpp"

namespace thermomap::gpu {

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";
constexpr std::uint32_t kRequiredApi = VK_API_VERSION_1_2;

std::string envOr(const char* name, const std::string& fallback = {}) {
  const char* value = std::getenv(name);
  return value ? std::string(value) : fallback;
}

bool hasExtension(const std::vector<VkExtensionProperties>& list, const char* name) {
  return std::any_of(list.begin(), list.end(),
                     [&](const VkExtensionProperties& e) { return std::strcmp(e.extensionName, name) == 0; });
}

std::vector<VkExtensionProperties> instanceExtensions(const char* layer) {
  std::uint32_t n = 0;
  TM_VK(vkEnumerateInstanceExtensionProperties(layer, &n, nullptr));
  std::vector<VkExtensionProperties> out(n);
  TM_VK(vkEnumerateInstanceExtensionProperties(layer, &n, out.data()));
  return out;
}

std::vector<VkExtensionProperties> deviceExtensions(VkPhysicalDevice physical) {
  std::uint32_t n = 0;
  TM_VK(vkEnumerateDeviceExtensionProperties(physical, nullptr, &n, nullptr));
  std::vector<VkExtensionProperties> out(n);
  TM_VK(vkEnumerateDeviceExtensionProperties(physical, nullptr, &n, out.data()));
  return out;
}

bool layerAvailable(const char* name) {
  std::uint32_t n = 0;
  TM_VK(vkEnumerateInstanceLayerProperties(&n, nullptr));
  std::vector<VkLayerProperties> layers(n);
  TM_VK(vkEnumerateInstanceLayerProperties(&n, layers.data()));
  return std::any_of(layers.begin(), layers.end(),
                     [&](const VkLayerProperties& l) { return std::strcmp(l.layerName, name) == 0; });
}

VKAPI_ATTR VkBool32 VKAPI_CALL onDebugMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                              VkDebugUtilsMessageTypeFlagsEXT,
                                              const VkDebugUtilsMessengerCallbackDataEXT* data,
                                              void* user) {
  if (severity < VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) return VK_FALSE;
  auto* impl = static_cast<Context::Impl*>(user);
  std::string text = std::string(severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT ? "error: " : "warning: ") +
                     (data->pMessage ? data->pMessage : "(no message)");
  std::cerr << "thermomap: Vulkan validation " << text << "\n";
  std::lock_guard lock(impl->messagesMutex);
  impl->messages.push_back(std::move(text));
  return VK_FALSE;
}

// The compute queue family: prefer one without graphics (a dedicated compute queue).
int computeQueueFamily(VkPhysicalDevice physical, std::uint32_t* timestampBits) {
  std::uint32_t n = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &n, nullptr);
  std::vector<VkQueueFamilyProperties> families(n);
  vkGetPhysicalDeviceQueueFamilyProperties(physical, &n, families.data());
  int best = -1;
  for (std::uint32_t i = 0; i < n; ++i) {
    if (!(families[i].queueFlags & VK_QUEUE_COMPUTE_BIT)) continue;
    const bool dedicated = !(families[i].queueFlags & VK_QUEUE_GRAPHICS_BIT);
    if (best < 0 || (dedicated && (families[static_cast<std::size_t>(best)].queueFlags & VK_QUEUE_GRAPHICS_BIT))) best = static_cast<int>(i);
  }
  if (best >= 0 && timestampBits) *timestampBits = families[static_cast<std::size_t>(best)].timestampValidBits;
  return best;
}

DeviceInfo queryDevice(VkPhysicalDevice physical, std::uint32_t index) {
  DeviceInfo info;
  info.index = index;
  VkPhysicalDeviceProperties base{};
  vkGetPhysicalDeviceProperties(physical, &base);
  info.name = base.deviceName;
  info.vendorId = base.vendorID;
  info.deviceId = base.deviceID;
  info.apiVersion = base.apiVersion;
  switch (base.deviceType) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: info.type = DeviceType::Discrete; break;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: info.type = DeviceType::Integrated; break;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: info.type = DeviceType::Virtual; break;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: info.type = DeviceType::Cpu; break;
    default: info.type = DeviceType::Other; break;
  }
  const VkPhysicalDeviceLimits& l = base.limits;
  info.limits.maxStorageBufferRange = l.maxStorageBufferRange;
  info.limits.maxTexelBufferElements = l.maxTexelBufferElements;
  info.limits.maxPushConstantsSize = l.maxPushConstantsSize;
  std::copy(std::begin(l.maxComputeWorkGroupCount), std::end(l.maxComputeWorkGroupCount),
            info.limits.maxComputeWorkGroupCount.begin());
  std::copy(std::begin(l.maxComputeWorkGroupSize), std::end(l.maxComputeWorkGroupSize),
            info.limits.maxComputeWorkGroupSize.begin());
  info.limits.maxComputeWorkGroupInvocations = l.maxComputeWorkGroupInvocations;
  info.limits.maxComputeSharedMemorySize = l.maxComputeSharedMemorySize;
  info.limits.timestampPeriodNs = l.timestampPeriod;

  std::uint32_t timestampBits = 0;
  const int family = computeQueueFamily(physical, &timestampBits);
  if (base.apiVersion < kRequiredApi) {
    info.whyNot = "Vulkan " + info.apiVersionString() + " < 1.2";
    return info;
  }
  if (family < 0) {
    info.whyNot = "no compute queue";
    return info;
  }
  info.usable = true;

  const auto extensions = deviceExtensions(physical);
  VkPhysicalDeviceVulkan12Properties p12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_PROPERTIES};
  VkPhysicalDeviceVulkan11Properties p11{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_PROPERTIES, &p12};
  VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &p11};
  vkGetPhysicalDeviceProperties2(physical, &props);
  info.driverName = p12.driverName;
  info.driverInfo = p12.driverInfo;
  info.subgroupSize = p11.subgroupSize;
  const bool computeSubgroups = p11.subgroupSupportedStages & VK_SHADER_STAGE_COMPUTE_BIT;
  const auto ops = p11.subgroupSupportedOperations;
  info.features.subgroupShuffle = computeSubgroups && (ops & VK_SUBGROUP_FEATURE_BASIC_BIT) &&
                                  (ops & VK_SUBGROUP_FEATURE_SHUFFLE_BIT);
  info.features.subgroupArithmetic = computeSubgroups && (ops & VK_SUBGROUP_FEATURE_BASIC_BIT) &&
                                     (ops & VK_SUBGROUP_FEATURE_ARITHMETIC_BIT);

  VkPhysicalDeviceShaderAtomicFloat2FeaturesEXT atomicFloat2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_ATOMIC_FLOAT_2_FEATURES_EXT};
  VkPhysicalDeviceShaderAtomicFloatFeaturesEXT atomicFloat{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_ATOMIC_FLOAT_FEATURES_EXT};
  VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
  VkPhysicalDeviceVulkan11Features f11{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES, &f12};
  void** tail = &f12.pNext;
  if (hasExtension(extensions, VK_EXT_SHADER_ATOMIC_FLOAT_EXTENSION_NAME)) {
    *tail = &atomicFloat;
    tail = &atomicFloat.pNext;
  }
  if (hasExtension(extensions, VK_EXT_SHADER_ATOMIC_FLOAT_2_EXTENSION_NAME)) *tail = &atomicFloat2;
  VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &f11};
  vkGetPhysicalDeviceFeatures2(physical, &features);
  info.features.shaderInt64 = features.features.shaderInt64;
  info.features.bufferInt64Atomics = f12.shaderBufferInt64Atomics && features.features.shaderInt64;
  info.features.bufferFloat32AtomicAdd = atomicFloat.shaderBufferFloat32AtomicAdd;
  info.features.bufferFloat32AtomicMinMax = atomicFloat2.shaderBufferFloat32AtomicMinMax;
  info.features.storageBuffer8Bit = f12.storageBuffer8BitAccess;
  info.features.storageBuffer16Bit = f11.storageBuffer16BitAccess;
  info.features.shaderFloat16 = f12.shaderFloat16;
  info.features.timestamps = timestampBits > 0 && l.timestampPeriod > 0;
  VkFormatProperties rgb8{};
  vkGetPhysicalDeviceFormatProperties(physical, VK_FORMAT_R8G8B8_UINT, &rgb8);
  info.features.rgb8TexelBuffers = (rgb8.bufferFeatures & VK_FORMAT_FEATURE_UNIFORM_TEXEL_BUFFER_BIT) != 0;
  info.features.privateSharedRows = info.type == DeviceType::Cpu && info.limits.maxComputeSharedMemorySize >= 32768;
  return info;
}

VkInstance createInstance(bool validation, void* debugUser, VkDebugUtilsMessengerCreateInfoEXT* messengerInfo) {
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "thermomap";
  app.pEngineName = "thermomap";
  app.apiVersion = kRequiredApi;

  const auto available = instanceExtensions(nullptr);
  std::vector<const char*> extensions;
  std::vector<const char*> layers;
  VkInstanceCreateInfo create{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  if (hasExtension(available, VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME)) {
    extensions.push_back(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME);
    create.flags |= VK_INSTANCE_CREATE_ENUMERATE_PORTABILITY_BIT_KHR;
  }
  VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
  VkValidationFeaturesEXT validationFeatures{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
  if (validation) {
    if (!layerAvailable(kValidationLayer))
      throw InputError(std::string("validation requested (THERMOMAP_VALIDATION=1) but ") + kValidationLayer +
                       " is not installed (Debian package vulkan-validationlayers)");
    layers.push_back(kValidationLayer);
    const auto layerExtensions = instanceExtensions(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    messengerInfo->pUserData = debugUser;
    const void* chain = messengerInfo;
    if (hasExtension(layerExtensions, VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME)) {
      extensions.push_back(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
      validationFeatures.enabledValidationFeatureCount = 1;
      validationFeatures.pEnabledValidationFeatures = enables;
      validationFeatures.pNext = messengerInfo;
      chain = &validationFeatures;
    }
    create.pNext = chain;  // also reports messages of vkCreateInstance itself
  }
  create.pApplicationInfo = &app;
  create.enabledLayerCount = static_cast<std::uint32_t>(layers.size());
  create.ppEnabledLayerNames = layers.data();
  create.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
  create.ppEnabledExtensionNames = extensions.data();
  VkInstance instance = VK_NULL_HANDLE;
  check(vkCreateInstance(&create, nullptr, &instance), "vkCreateInstance",
        "is a Vulkan driver installed? tests use Mesa's lavapipe (mesa-vulkan-drivers)");
  return instance;
}

std::vector<VkPhysicalDevice> physicalDevices(VkInstance instance) {
  std::uint32_t n = 0;
  TM_VK(vkEnumeratePhysicalDevices(instance, &n, nullptr));
  std::vector<VkPhysicalDevice> out(n);
  TM_VK(vkEnumeratePhysicalDevices(instance, &n, out.data()));
  return out;
}

VkDebugUtilsMessengerCreateInfoEXT messengerCreateInfo() {
  VkDebugUtilsMessengerCreateInfoEXT info{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  info.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  info.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                     VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  info.pfnUserCallback = onDebugMessage;
  return info;
}

}  // namespace

ContextOptions ContextOptions::fromEnvironment() {
  ContextOptions options;
  options.device = envOr("THERMOMAP_DEVICE");
  options.validation = envOr("THERMOMAP_VALIDATION") == "1";
  std::stringstream list(envOr("THERMOMAP_DISABLE"));
  for (std::string item; std::getline(list, item, ',');) {
    if (item == "int64-atomics") options.disableInt64Atomics = true;
    else if (item == "subgroups") options.disableSubgroups = true;
    else if (item == "host-visible") options.forceStaging = true;
    else if (item == "rgb8-texels") options.disableRgb8Texels = true;
    else if (item == "private-rows") options.disablePrivateSharedRows = true;
    else if (!item.empty())
      throw InputError("THERMOMAP_DISABLE: unknown feature '" + item +
                       "' (known: int64-atomics, subgroups, host-visible, rgb8-texels, private-rows)");
  }
  return options;
}

std::vector<DeviceInfo> Context::enumerateDevices() {
  VkDebugUtilsMessengerCreateInfoEXT unused = messengerCreateInfo();
  VkInstance instance = createInstance(false, nullptr, &unused);
  std::vector<DeviceInfo> out;
  try {
    const auto devices = physicalDevices(instance);
    for (std::uint32_t i = 0; i < devices.size(); ++i) out.push_back(queryDevice(devices[i], i));
  } catch (...) {
    vkDestroyInstance(instance, nullptr);
    throw;
  }
  vkDestroyInstance(instance, nullptr);
  return out;
}

Context::Context(ContextOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.options = std::move(options);
  VkDebugUtilsMessengerCreateInfoEXT messengerInfo = messengerCreateInfo();
  s.instance = createInstance(s.options.validation, &s, &messengerInfo);
  if (s.options.validation) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(s.instance, "vkCreateDebugUtilsMessengerEXT"));
    if (!create) throw GpuError("vkCreateDebugUtilsMessengerEXT not available with validation on");
    TM_VK(create(s.instance, &messengerInfo, nullptr, &s.messenger));
    s.setObjectName = reinterpret_cast<PFN_vkSetDebugUtilsObjectNameEXT>(
        vkGetInstanceProcAddr(s.instance, "vkSetDebugUtilsObjectNameEXT"));
  }

  const auto devices = physicalDevices(s.instance);
  std::vector<DeviceInfo> infos;
  for (std::uint32_t i = 0; i < devices.size(); ++i) infos.push_back(queryDevice(devices[i], i));
  const std::size_t chosen = selectDevice(infos, s.options.device);
  s.physical = devices[chosen];
  s.info = infos[chosen];
  s.queueFamily = static_cast<std::uint32_t>(computeQueueFamily(s.physical, &s.timestampValidBits));

  DeviceFeatures& f = s.info.features;
  if (s.options.disableInt64Atomics) f.bufferInt64Atomics = false;
  if (s.options.disableSubgroups) f.subgroupShuffle = f.subgroupArithmetic = false;
  if (s.options.disableRgb8Texels) f.rgb8TexelBuffers = false;
  if (s.options.disablePrivateSharedRows) f.privateSharedRows = false;
  if (s.options.maxStorageBufferRange)
    s.info.limits.maxStorageBufferRange = std::min(s.info.limits.maxStorageBufferRange, s.options.maxStorageBufferRange);

  const auto extensions = deviceExtensions(s.physical);
  std::vector<const char*> enabled;
  if (hasExtension(extensions, "VK_KHR_portability_subset")) enabled.push_back("VK_KHR_portability_subset");
  VkPhysicalDeviceShaderAtomicFloatFeaturesEXT atomicFloat{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_ATOMIC_FLOAT_FEATURES_EXT};
  VkPhysicalDeviceVulkan12Features f12{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_2_FEATURES};
  VkPhysicalDeviceVulkan11Features f11{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_VULKAN_1_1_FEATURES, &f12};
  VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2, &f11};
  features.features.shaderInt64 = f.shaderInt64;
  f12.shaderBufferInt64Atomics = f.bufferInt64Atomics;
  f12.storageBuffer8BitAccess = f.storageBuffer8Bit;
  f12.shaderFloat16 = f.shaderFloat16;
  f11.storageBuffer16BitAccess = f.storageBuffer16Bit;
  VkPhysicalDeviceShaderAtomicFloat2FeaturesEXT atomicFloat2{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_ATOMIC_FLOAT_2_FEATURES_EXT};
  void** tail = &f12.pNext;
  if (f.bufferFloat32AtomicAdd) {
    enabled.push_back(VK_EXT_SHADER_ATOMIC_FLOAT_EXTENSION_NAME);
    atomicFloat.shaderBufferFloat32AtomicAdd = VK_TRUE;
    *tail = &atomicFloat;
    tail = &atomicFloat.pNext;
  }
  if (f.bufferFloat32AtomicMinMax) {
    enabled.push_back(VK_EXT_SHADER_ATOMIC_FLOAT_2_EXTENSION_NAME);
    atomicFloat2.shaderBufferFloat32AtomicMinMax = VK_TRUE;
    *tail = &atomicFloat2;
  }

  const float priority = 1.0f;
  VkDeviceQueueCreateInfo queue{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  queue.queueFamilyIndex = s.queueFamily;
  queue.queueCount = 1;
  queue.pQueuePriorities = &priority;
  VkDeviceCreateInfo create{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO, &features};
  create.queueCreateInfoCount = 1;
  create.pQueueCreateInfos = &queue;
  create.enabledExtensionCount = static_cast<std::uint32_t>(enabled.size());
  create.ppEnabledExtensionNames = enabled.data();
  check(vkCreateDevice(s.physical, &create, nullptr, &s.device), "vkCreateDevice", s.info.name);
  vkGetDeviceQueue(s.device, s.queueFamily, 0, &s.queue);
  vkGetPhysicalDeviceMemoryProperties(s.physical, &s.memory);

  VkCommandPoolCreateInfo pool{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pool.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
  pool.queueFamilyIndex = s.queueFamily;
  TM_VK(vkCreateCommandPool(s.device, &pool, nullptr, &s.transferPool));
}

Context::~Context() = default;

Context::Impl::~Impl() {
  if (device) {
    vkDeviceWaitIdle(device);
    pipelines.clear();
    if (transferPool) vkDestroyCommandPool(device, transferPool, nullptr);
    vkDestroyDevice(device, nullptr);
  }
  if (messenger) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(instance, messenger, nullptr);
  }
  if (instance) vkDestroyInstance(instance, nullptr);
}

const DeviceInfo& Context::device() const { return impl_->info; }
const ContextOptions& Context::options() const { return impl_->options; }

std::vector<std::string> Context::validationMessages() const {
  std::lock_guard lock(impl_->messagesMutex);
  return impl_->messages;
}

QueueCounters Context::queueCounters() const { return {impl_->submissions.load(), impl_->hostWaits.load()}; }

void Context::clearValidationMessages() {
  std::lock_guard lock(impl_->messagesMutex);
  impl_->messages.clear();
}

int Context::Impl::findMemoryType(std::uint32_t typeBits, VkMemoryPropertyFlags required) const {
  for (std::uint32_t i = 0; i < memory.memoryTypeCount; ++i)
    if ((typeBits & (1u << i)) && (memory.memoryTypes[i].propertyFlags & required) == required)
      return static_cast<int>(i);
  return -1;
}

void Context::Impl::submit(const VkSubmitInfo& submitInfo, VkFence fence) {
  std::lock_guard lock(queueMutex);
  TM_VK(vkQueueSubmit(queue, 1, &submitInfo, fence));
  ++submissions;
}

void Context::Impl::submitNow(const std::function<void(VkCommandBuffer)>& record) {
  VkCommandBufferAllocateInfo alloc{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  alloc.commandPool = transferPool;
  alloc.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  alloc.commandBufferCount = 1;
  VkCommandBuffer cb = VK_NULL_HANDLE;
  {
    std::lock_guard lock(queueMutex);  // the pool is shared by all threads
    TM_VK(vkAllocateCommandBuffers(device, &alloc, &cb));
  }
  VkFence fence = VK_NULL_HANDLE;
  auto cleanup = [&] {
    if (fence) vkDestroyFence(device, fence, nullptr);
    std::lock_guard lock(queueMutex);
    vkFreeCommandBuffers(device, transferPool, 1, &cb);
  };
  try {
    VkCommandBufferBeginInfo begin{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    begin.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    TM_VK(vkBeginCommandBuffer(cb, &begin));
    record(cb);
    TM_VK(vkEndCommandBuffer(cb));
    VkFenceCreateInfo fenceInfo{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    TM_VK(vkCreateFence(device, &fenceInfo, nullptr, &fence));
    VkSubmitInfo submitInfo{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    submitInfo.commandBufferCount = 1;
    submitInfo.pCommandBuffers = &cb;
    submit(submitInfo, fence);
    ++hostWaits;
    TM_VK(vkWaitForFences(device, 1, &fence, VK_TRUE, UINT64_MAX));
  } catch (...) {
    cleanup();
    throw;
  }
  cleanup();
}

void Context::Impl::name(VkObjectType type, std::uint64_t handle, const std::string& label) const {
  if (!setObjectName || label.empty()) return;
  VkDebugUtilsObjectNameInfoEXT nameInfo{VK_STRUCTURE_TYPE_DEBUG_UTILS_OBJECT_NAME_INFO_EXT};
  nameInfo.objectType = type;
  nameInfo.objectHandle = handle;
  nameInfo.pObjectName = label.c_str();
  setObjectName(device, &nameInfo);
}

}  // namespace thermomap::gpu
