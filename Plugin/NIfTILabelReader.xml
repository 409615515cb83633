<ServerManagerConfiguration>
  <ProxyGroup name="sources">
    <!-- File > Open of a .nii / .nii.gz: the image placed by its sform/qform (RAS, as the
         voxeltet tool places it), ready for VoxelTet Mesher. -->
    <SourceProxy name="NIfTILabelReader" class="vtkNIfTILabelReader"
                 label="NIfTI image (VoxelTet)">
      <Documentation short_help="Reads a NIfTI-1/-2 volume in its scanner coordinates.">
        Reads .nii and .nii.gz files with VTK's NIfTI reader and places the image by its
        header: the sform when sform_code &gt; 0, else the qform, else pixdim only. The
        coordinates are NIfTI's RAS world coordinates (usually mm).
      </Documentation>
      <StringVectorProperty name="FileName" command="SetFileName" number_of_elements="1"
                            animateable="0" panel_visibility="never">
        <FileListDomain name="files"/>
        <Documentation>The NIfTI file.</Documentation>
      </StringVectorProperty>
      <PropertyGroup label="File">
        <Property name="FileName"/>
      </PropertyGroup>
      <Hints>
        <ReaderFactory extensions="nii nii.gz" file_description="NIfTI image (VoxelTet)"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
