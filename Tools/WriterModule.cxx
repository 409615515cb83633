#include "WriterModule.h"

#include <dlfcn.h>
#include <unistd.h>

#include <climits>

namespace voxeltet
{
namespace
{
/// The folder of the running executable, with its trailing '/'; empty if unknown.
std::string ExecutableFolder()
{
  char path[PATH_MAX];
  const ssize_t length = readlink("/proc/self/exe", path, sizeof(path) - 1);
  if (length <= 0)
  {
    return std::string();
  }
  const std::string exe(path, static_cast<size_t>(length));
  const auto slash = exe.find_last_of('/');
  return slash == std::string::npos ? std::string() : exe.substr(0, slash + 1);
}

void* OpenModule(std::string& error)
{
  static void* handle = nullptr;
  if (handle)
  {
    return handle;
  }
  const std::string module = VOXELTET_WRITERS_MODULE;
  const std::string folder = ExecutableFolder();
  if (!folder.empty())
  {
    handle = dlopen((folder + module).c_str(), RTLD_NOW | RTLD_LOCAL);
  }
  if (!handle)
  {
    const auto slash = module.find_last_of('/');
    const std::string name = slash == std::string::npos ? module : module.substr(slash + 1);
    handle = dlopen(name.c_str(), RTLD_NOW | RTLD_LOCAL);
  }
  if (!handle)
  {
    const char* message = dlerror();
    error = "cannot load the writers' module " + folder + module + ": " +
            (message ? message : "unknown error");
  }
  return handle;
}
} // namespace

MeshWriter LoadMeshWriter(const char* symbol, std::string& error)
{
  void* handle = OpenModule(error);
  if (!handle)
  {
    return nullptr;
  }
  dlerror();
  void* function = dlsym(handle, symbol);
  if (!function)
  {
    const char* message = dlerror();
    error = std::string("the writers' module has no ") + symbol + ": " +
            (message ? message : "unknown error");
    return nullptr;
  }
  return reinterpret_cast<MeshWriter>(function);
}
} // namespace voxeltet
