// SPDX-License-Identifier: MIT
#include <cstring>
#include <string>
#include <utility>

#include "backends/vulkan_rt/VulkanContext.h"

namespace cinetrack {

namespace {

// A memory type for a buffer: host-visible and coherent (preferring cached), or
// device-local; -1 when there is none.
int bufferMemoryType(const VulkanContext& ctx, uint32_t typeBits, bool hostVisible) {
  return hostVisible ? ctx.findMemoryType(typeBits,
                                          VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT |
                                              VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                                          VK_MEMORY_PROPERTY_HOST_CACHED_BIT)
                     : ctx.findMemoryType(typeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, 0);
}

bool isHostCoherent(const VulkanContext& ctx, int type) {
  constexpr VkMemoryPropertyFlags kHostCoherent =
      VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
  return (ctx.memoryProperties().memoryTypes[type].propertyFlags & kHostCoherent) == kHostCoherent;
}

}  // namespace

Result<std::unique_ptr<VulkanBuffer>> VulkanBuffer::create(std::shared_ptr<VulkanContext> context,
                                                           VkDeviceSize size,
                                                           VkBufferUsageFlags usage,
                                                           bool hostVisible) {
  std::unique_ptr<VulkanBuffer> buffer(new VulkanBuffer());
  buffer->context_ = std::move(context);
  VulkanContext& ctx = *buffer->context_;
  if (ctx.isDeviceLost()) return ctx.deviceLostStatus("create buffer");
  if (size == 0) size = 4;  // a zero-sized buffer is invalid; callers may have nothing yet
  if (!hostVisible) usage |= VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  buffer->size_ = size;

  auto info = vulkanStruct<VkBufferCreateInfo>(VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO);
  info.size = size;
  info.usage = usage;
  info.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  if (VkResult r = ctx.fn().vkCreateBuffer(ctx.device(), &info, nullptr, &buffer->buffer_);
      r != VK_SUCCESS) {
    buffer->buffer_ = VK_NULL_HANDLE;
    return ctx.statusOf(r, "create buffer of " + std::to_string(size) + " bytes");
  }
  if (Status s = buffer->allocateMemory(usage, hostVisible); !s) return s;
  return buffer;
}

Status VulkanBuffer::allocateMemory(VkBufferUsageFlags usage, bool hostVisible) {
  VulkanContext& ctx = *context_;
  const VulkanFunctions& fn = ctx.fn();
  VkMemoryRequirements requirements;
  fn.vkGetBufferMemoryRequirements(ctx.device(), buffer_, &requirements);
  const int type = bufferMemoryType(ctx, requirements.memoryTypeBits, hostVisible);
  if (type < 0)
    return Status(StatusCode::Internal, std::string("vulkan: no ") +
                                            (hostVisible ? "host-visible" : "device-local") +
                                            " memory type for a buffer");
  auto flags =
      vulkanStruct<VkMemoryAllocateFlagsInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_FLAGS_INFO);
  flags.flags = VK_MEMORY_ALLOCATE_DEVICE_ADDRESS_BIT;
  auto alloc = vulkanStruct<VkMemoryAllocateInfo>(VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO);
  const bool wantsAddress = (usage & VK_BUFFER_USAGE_SHADER_DEVICE_ADDRESS_BIT) != 0;
  if (wantsAddress) alloc.pNext = &flags;
  alloc.allocationSize = requirements.size;
  alloc.memoryTypeIndex = static_cast<uint32_t>(type);
  if (VkResult r = fn.vkAllocateMemory(ctx.device(), &alloc, nullptr, &memory_); r != VK_SUCCESS) {
    memory_ = VK_NULL_HANDLE;
    return ctx.statusOf(r, "allocate " + std::to_string(requirements.size) + " bytes");
  }
  if (VkResult r = fn.vkBindBufferMemory(ctx.device(), buffer_, memory_, 0); r != VK_SUCCESS)
    return ctx.statusOf(r, "bind buffer memory");
  if (isHostCoherent(ctx, type) && (hostVisible || !ctx.stagingForced())) {
    if (VkResult r = fn.vkMapMemory(ctx.device(), memory_, 0, VK_WHOLE_SIZE, 0, &mapped_);
        r != VK_SUCCESS)
      return ctx.statusOf(r, "map buffer memory");
  }
  if (wantsAddress) {
    auto addressInfo =
        vulkanStruct<VkBufferDeviceAddressInfo>(VK_STRUCTURE_TYPE_BUFFER_DEVICE_ADDRESS_INFO);
    addressInfo.buffer = buffer_;
    address_ = fn.vkGetBufferDeviceAddress(ctx.device(), &addressInfo);
  }
  return Status::ok();
}

VulkanBuffer::~VulkanBuffer() {
  if (!context_) return;
  const VulkanFunctions& fn = context_->fn();
  if (buffer_) fn.vkDestroyBuffer(context_->device(), buffer_, nullptr);
  if (memory_) fn.vkFreeMemory(context_->device(), memory_, nullptr);  // unmaps too
}

Status VulkanBuffer::upload(const void* data, VkDeviceSize bytes, VkDeviceSize offset) {
  if (bytes == 0) return Status::ok();
  if (offset + bytes > size_)
    return {StatusCode::Internal, "vulkan: upload past the end of a buffer"};
  if (mapped_) {
    std::memcpy(static_cast<char*>(mapped_) + offset, data, bytes);
    return Status::ok();
  }
  auto staging = create(context_, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, true);
  if (!staging) return staging.status();
  std::memcpy(staging.value()->map(), data, bytes);
  const VulkanFunctions& fn = context_->fn();
  return context_->submitAndWait(
      [&](VkCommandBuffer cmd) {
        VkBufferCopy region{0, offset, bytes};
        fn.vkCmdCopyBuffer(cmd, staging.value()->handle(), buffer_, 1, &region);
        recordMemoryBarrier(fn, cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                            VK_PIPELINE_STAGE_ALL_COMMANDS_BIT,
                            VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT);
      },
      "staged upload");
}

Status VulkanBuffer::download(void* data, VkDeviceSize bytes, VkDeviceSize offset) const {
  if (bytes == 0) return Status::ok();
  if (offset + bytes > size_)
    return {StatusCode::Internal, "vulkan: download past the end of a buffer"};
  if (mapped_) {
    std::memcpy(data, static_cast<const char*>(mapped_) + offset, bytes);
    return Status::ok();
  }
  auto staging = create(context_, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, true);
  if (!staging) return staging.status();
  const VulkanFunctions& fn = context_->fn();
  Status s = context_->submitAndWait(
      [&](VkCommandBuffer cmd) {
        recordMemoryBarrier(fn, cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_ACCESS_MEMORY_WRITE_BIT,
                            VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
        VkBufferCopy region{offset, 0, bytes};
        fn.vkCmdCopyBuffer(cmd, buffer_, staging.value()->handle(), 1, &region);
        recordMemoryBarrier(fn, cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                            VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
      },
      "staged download");
  if (!s) return s;
  std::memcpy(data, staging.value()->map(), bytes);
  return Status::ok();
}

}  // namespace cinetrack
