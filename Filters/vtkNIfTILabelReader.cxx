#include "vtkNIfTILabelReader.h"

#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkDataObject.h>
#include <vtkImageData.h>
#include <vtkInformation.h>
#include <vtkInformationVector.h>
#include <vtkMatrix4x4.h>
#include <vtkNIFTIImageHeader.h>
#include <vtkNIFTIImageReader.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkStreamingDemandDrivenPipeline.h>
#include <vtksys/SystemTools.hxx>

#include <cmath>
#include <sstream>

vtkStandardNewMacro(vtkNIfTILabelReader);

namespace
{
/// Keeps the first error of the wrapped reader (observed errors are not printed by VTK).
class ErrorCatcher : public vtkCommand
{
public:
  static ErrorCatcher* New() { return new ErrorCatcher; }
  void Execute(vtkObject*, unsigned long, void* callData) override
  {
    if (this->Message.empty())
    {
      this->Message = callData ? static_cast<const char*>(callData) : "error";
      // "ERROR: In file, line N\nvtkNIFTIImageReader (0x...): text": keep the text.
      const auto colon = this->Message.find("): ");
      if (colon != std::string::npos)
      {
        this->Message = this->Message.substr(colon + 3);
      }
      while (
        !this->Message.empty() && (this->Message.back() == '\n' || this->Message.back() == ' '))
      {
        this->Message.pop_back();
      }
    }
  }
  std::string Message;
};

bool Finite(const double* v, int n)
{
  for (int i = 0; i < n; ++i)
  {
    if (!std::isfinite(v[i]))
    {
      return false;
    }
  }
  return true;
}

/// world = M * (origin + index * spacing): Direction, Spacing, Origin of the same mapping.
/// False when the 3x3 part is not a rotation/reflection times a scaling per axis.
bool GeometryFromMatrix(vtkMatrix4x4* m,
  const double spacing[3],
  const double origin[3],
  double outSpacing[3],
  double outOrigin[3],
  double direction[9])
{
  for (int a = 0; a < 3; ++a)
  {
    double n2 = 0;
    for (int r = 0; r < 3; ++r)
    {
      n2 += m->GetElement(r, a) * m->GetElement(r, a);
    }
    const double n = std::sqrt(n2);
    if (!std::isfinite(n) || n <= 0)
    {
      return false;
    }
    outSpacing[a] = n * spacing[a];
    for (int r = 0; r < 3; ++r)
    {
      direction[3 * r + a] = m->GetElement(r, a) / n;
    }
  }
  for (int a = 0; a < 3; ++a)
  {
    for (int b = a + 1; b < 3; ++b)
    {
      double dot = 0;
      for (int r = 0; r < 3; ++r)
      {
        dot += direction[3 * r + a] * direction[3 * r + b];
      }
      if (std::abs(dot) > 1e-4)
      {
        return false;
      }
    }
  }
  for (int r = 0; r < 3; ++r)
  {
    outOrigin[r] = m->GetElement(r, 3);
    for (int c = 0; c < 3; ++c)
    {
      outOrigin[r] += m->GetElement(r, c) * origin[c];
    }
  }
  return true;
}
/// A single-file .nii must hold vox_offset + its voxels: vtkNIFTIImageReader reads a truncated
/// one without complaint (the missing voxels are zeros). The error, or an empty string.
std::string CheckFileSize(const std::string& path, vtkNIFTIImageHeader* header)
{
  const std::string lower = vtksys::SystemTools::LowerCase(path);
  if (lower.size() <= 4 || lower.compare(lower.size() - 4, 4, ".nii") != 0)
  {
    return {};
  }
  long long voxels = 1;
  const int ndim = static_cast<int>(header->GetDim(0));
  for (int d = 1; d <= ndim && d <= 7; ++d)
  {
    voxels *= std::max<long long>(1, static_cast<long long>(header->GetDim(d)));
  }
  const long long needed =
    static_cast<long long>(header->GetVoxOffset()) + voxels * (header->GetBitPix() / 8);
  const long long size = static_cast<long long>(vtksys::SystemTools::FileLength(path));
  if (size >= needed)
  {
    return {};
  }
  std::ostringstream s;
  s << "'" << path << "' is truncated: " << size << " bytes where its header needs " << needed;
  return s.str();
}

/// The voxel spacing must be finite and positive. The error, or an empty string.
std::string CheckSpacing(const std::string& path,
  vtkNIFTIImageHeader* header,
  const double* spacing)
{
  for (int a = 0; a < 3; ++a)
  {
    if (!std::isfinite(spacing[a]) || spacing[a] <= 0 || !std::isfinite(header->GetPixDim(a + 1)) ||
        header->GetPixDim(a + 1) < 0)
    {
      std::ostringstream s;
      s << "'" << path << "': the voxel spacing (pixdim " << header->GetPixDim(1) << " "
        << header->GetPixDim(2) << " " << header->GetPixDim(3) << ") is not finite and positive";
      return s.str();
    }
  }
  return {};
}

/// Where the image lies: the transform used (sform, qform or pixdim), or the error; a warning.
struct Placement
{
  std::string Transform, Error, Warning;
};

/// The sform when it is a rigid map with scaling, else the qform when it is a rotation, else
/// the pixdim spacing alone (no transform in the header).
Placement PlaceImage(vtkNIFTIImageReader* reader,
  vtkNIFTIImageHeader* header,
  const std::string& path,
  bool flippedWarning,
  const double* spacing,
  const double* origin,
  double* outSpacing,
  double* outOrigin,
  double* outDirection)
{
  vtkMatrix4x4* sform = header->GetSFormCode() > 0 ? reader->GetSFormMatrix() : nullptr;
  vtkMatrix4x4* qform = header->GetQFormCode() > 0 ? reader->GetQFormMatrix() : nullptr;
  for (vtkMatrix4x4* m : { sform, qform })
  {
    if (m && !Finite(&m->Element[0][0], 16))
    {
      return { {},
        "'" + path + "': the " + (m == sform ? "sform" : "qform") +
          " transform of the header is not finite",
        {} };
    }
  }
  if (sform && GeometryFromMatrix(sform, spacing, origin, outSpacing, outOrigin, outDirection))
  {
    return { "sform",
      {},
      qform && flippedWarning
        ? "'" + path + "': the sform and the qform differ in handedness; the sform places the image"
        : std::string() };
  }
  if (sform && !qform)
  {
    return { {},
      "'" + path +
        "': the sform has shear (its axes are not orthogonal) and there is no qform: a sheared "
        "grid cannot be meshed",
      {} };
  }
  const std::string shear =
    sform ? "'" + path + "': the sform has shear; the qform places the image" : std::string();
  if (qform && GeometryFromMatrix(qform, spacing, origin, outSpacing, outOrigin, outDirection))
  {
    return { "qform", {}, shear };
  }
  if (qform)
  {
    return { {}, "'" + path + "': the qform is not a rotation", shear };
  }
  for (int a = 0; a < 3; ++a)
  {
    outSpacing[a] = spacing[a];
    outOrigin[a] = origin[a];
  }
  const double identity[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  std::copy(identity, identity + 9, outDirection);
  return { "pixdim", {}, {} };
}
} // namespace

vtkNIfTILabelReader::vtkNIfTILabelReader()
{
  this->SetNumberOfInputPorts(0);
  this->SetNumberOfOutputPorts(1);
}

vtkNIfTILabelReader::~vtkNIfTILabelReader()
{
  this->SetFileName(nullptr);
}

int vtkNIfTILabelReader::CanReadFile(const char* fileName)
{
  vtkNew<vtkNIFTIImageReader> reader;
  return fileName && reader->CanReadFile(fileName) ? 1 : 0;
}

bool vtkNIfTILabelReader::ReadGeometry()
{
  this->Error.clear();
  this->LastTransform.clear();
  if (!this->FileName || !*this->FileName)
  {
    this->Error = "no FileName";
    return false;
  }
  const std::string path = this->FileName;
  if (!vtksys::SystemTools::FileExists(path, true))
  {
    this->Error = "no such file: '" + path + "'";
    return false;
  }
  vtkNew<vtkNIFTIImageReader> reader;
  if (!reader->CanReadFile(path.c_str()))
  {
    this->Error = "'" + path + "' is not a NIfTI file";
    return false;
  }
  vtkNew<ErrorCatcher> catcher;
  reader->AddObserver(vtkCommand::ErrorEvent, catcher);
  // "SFormMatrix is flipped compared to QFormMatrix": handled here (the sform is used as
  // stored), said below in the reader's own words.
  vtkNew<ErrorCatcher> warnings;
  reader->AddObserver(vtkCommand::WarningEvent, warnings);
  reader->SetFileName(path.c_str());
  reader->UpdateInformation();
  vtkNIFTIImageHeader* header = reader->GetNIFTIHeader();
  if (!catcher->Message.empty() || !header)
  {
    this->Error = "cannot read the NIfTI header of '" + path +
                  "': " + (catcher->Message.empty() ? "no header" : catcher->Message);
    return false;
  }
  vtkInformation* info = reader->GetOutputInformation(0);
  info->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), this->Extent);
  double spacing[3] = { 1, 1, 1 }, origin[3] = { 0, 0, 0 };
  info->Get(vtkDataObject::SPACING(), spacing);
  info->Get(vtkDataObject::ORIGIN(), origin);
  this->ScalarType = reader->GetDataScalarType();
  this->NumberOfComponents = reader->GetNumberOfScalarComponents();
  // scl_slope = 0 means "no scaling" (NIfTI-1); otherwise value = slope * stored + inter.
  this->Slope = header->GetSclSlope() == 0.0 ? 1.0 : header->GetSclSlope();
  this->Intercept = header->GetSclSlope() == 0.0 ? 0.0 : header->GetSclInter();
  if (!std::isfinite(this->Slope) || !std::isfinite(this->Intercept))
  {
    this->Error = "'" + path + "': scl_slope or scl_inter is not finite";
    return false;
  }
  if (this->Slope != 1.0 || this->Intercept != 0.0)
  {
    this->ScalarType = this->ScalarType == VTK_DOUBLE ? VTK_DOUBLE : VTK_FLOAT;
  }

  std::string error = CheckFileSize(path, header);
  error = error.empty() ? CheckSpacing(path, header, spacing) : error;
  const Placement place = error.empty() ? PlaceImage(reader,
                                            header,
                                            path,
                                            warnings->Message.find("flipped") != std::string::npos,
                                            spacing,
                                            origin,
                                            this->Spacing,
                                            this->Origin,
                                            this->Direction)
                                        : Placement{ {}, error, {} };
  if (!place.Warning.empty())
  {
    vtkWarningMacro(<< place.Warning);
  }
  if (!place.Error.empty())
  {
    this->Error = place.Error;
    return false;
  }
  this->LastTransform = place.Transform;
  return true;
}

int vtkNIfTILabelReader::RequestInformation(vtkInformation*,
  vtkInformationVector**,
  vtkInformationVector* outputVector)
{
  if (!this->ReadGeometry())
  {
    vtkErrorMacro(<< this->Error);
    return 0;
  }
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  outInfo->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), this->Extent, 6);
  outInfo->Set(vtkDataObject::SPACING(), this->Spacing, 3);
  outInfo->Set(vtkDataObject::ORIGIN(), this->Origin, 3);
  outInfo->Set(vtkDataObject::DIRECTION(), this->Direction, 9);
  vtkDataObject::SetPointDataActiveScalarInfo(outInfo, this->ScalarType, this->NumberOfComponents);
  return 1;
}

int vtkNIfTILabelReader::RequestData(vtkInformation*,
  vtkInformationVector**,
  vtkInformationVector* outputVector)
{
  vtkImageData* output = vtkImageData::GetData(outputVector, 0);
  output->Initialize();
  if (this->LastTransform.empty() && !this->ReadGeometry())
  {
    vtkErrorMacro(<< this->Error);
    return 0;
  }
  this->UpdateProgress(0.0);
  vtkNew<vtkNIFTIImageReader> reader;
  vtkNew<ErrorCatcher> catcher;
  reader->AddObserver(vtkCommand::ErrorEvent, catcher);
  vtkNew<ErrorCatcher> warnings; // said once by ReadGeometry
  reader->AddObserver(vtkCommand::WarningEvent, warnings);
  reader->SetFileName(this->FileName);
  reader->Update();
  vtkImageData* image = reader->GetOutput();
  int extent[6];
  image->GetExtent(extent);
  bool same = true;
  for (int i = 0; i < 6; ++i)
  {
    same = same && extent[i] == this->Extent[i];
  }
  vtkDataArray* scalars = image->GetPointData()->GetScalars();
  if (!catcher->Message.empty() || !same || !scalars ||
      scalars->GetNumberOfTuples() != image->GetNumberOfPoints())
  {
    vtkErrorMacro(<< "cannot read the voxels of '" << this->FileName << "': "
                  << (catcher->Message.empty() ? "no or too few voxels" : catcher->Message));
    this->LastTransform.clear();
    return 0;
  }
  output->ShallowCopy(image);
  if (this->Slope != 1.0 || this->Intercept != 0.0)
  {
    vtkSmartPointer<vtkDataArray> scaled;
    scaled.TakeReference(vtkDataArray::CreateDataArray(this->ScalarType));
    scaled->SetName(scalars->GetName());
    scaled->SetNumberOfComponents(scalars->GetNumberOfComponents());
    scaled->SetNumberOfTuples(scalars->GetNumberOfTuples());
    const vtkIdType n = scalars->GetNumberOfTuples();
    const int nc = scalars->GetNumberOfComponents();
    for (vtkIdType i = 0; i < n; ++i)
    {
      if (i % 1048576 == 0 && this->CheckAbort())
      {
        output->Initialize();
        return 1;
      }
      for (int c = 0; c < nc; ++c)
      {
        scaled->SetComponent(i, c, this->Slope * scalars->GetComponent(i, c) + this->Intercept);
      }
    }
    output->GetPointData()->SetScalars(scaled);
  }
  output->SetSpacing(this->Spacing);
  output->SetOrigin(this->Origin);
  output->SetDirectionMatrix(this->Direction);
  this->UpdateProgress(1.0);
  return 1;
}

void vtkNIfTILabelReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "LastTransform: " << this->LastTransform << "\n";
  os << indent << "Slope, Intercept: " << this->Slope << ", " << this->Intercept << "\n";
}
