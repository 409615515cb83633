// voxeltet-volumes: writes one of the synthetic label volumes (Core/Common/SyntheticVolumes)
// as a compressed .vti with a point array "Labels", as VTK's image readers deliver voxels.
#include "Common/SyntheticVolumes.h"

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLImageDataWriter.h>

#include <cstdlib>
#include <iostream>
#include <stdexcept>
#include <string>

int main(int argc, char* argv[])
{
  if (argc != 4)
  {
    std::cerr << "usage: voxeltet-volumes NAME N OUTPUT.vti\nnames:";
    for (const auto& n : voxeltet::SyntheticVolumeNames())
    {
      std::cerr << " " << n;
    }
    std::cerr << "\n";
    return 2;
  }
  voxeltet::LabelGrid grid;
  try
  {
    grid = voxeltet::MakeVolume(argv[1], std::atoi(argv[2]));
  }
  catch (const std::exception& e)
  {
    std::cerr << "voxeltet-volumes: " << e.what() << "\n";
    return 2;
  }
  const auto& g = grid.Geometry;
  vtkNew<vtkImageData> image;
  image->SetDimensions(g.Dims[0], g.Dims[1], g.Dims[2]);
  image->SetSpacing(g.Spacing.data());
  image->SetOrigin(g.Origin.data());
  vtkNew<vtkUnsignedCharArray> labels;
  labels->SetName("Labels");
  const auto raw = voxeltet::RawLabels(grid);
  labels->SetNumberOfValues(static_cast<vtkIdType>(raw.size()));
  for (std::size_t p = 0; p < raw.size(); ++p)
  {
    labels->SetValue(static_cast<vtkIdType>(p), static_cast<unsigned char>(raw[p]));
  }
  image->GetPointData()->SetScalars(labels);
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->SetInputData(image);
  writer->SetFileName(argv[3]);
  writer->SetCompressorTypeToZLib();
  if (writer->Write() != 1)
  {
    std::cerr << "voxeltet-volumes: cannot write " << argv[3] << "\n";
    return 1;
  }
  return 0;
}
