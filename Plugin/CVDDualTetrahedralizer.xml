<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="CVDDualTetrahedralizer" class="vtkCVDDualTetrahedralizer"
                 label="VoxelTet CVD Dual Tetrahedralizer">
      <Documentation short_help="Tetrahedralise the sites of a discrete CVD clustering."
                     long_help="Builds a valid multi-material tetrahedral mesh whose vertices are the clustering's sites (Delaunay with exact predicates, tets labelled by the voxels they cover, material boundaries repaired into closed manifolds), as the dual of the clustering (Dardenne, Valette et al. 2009, section 4.2).">
        Input: the clustered image of DiscreteCVDClustering (and optionally its sites).
        Output: tetrahedra with cell data MaterialId, point data VertexClass and ClusterId, and
        the agreement with the discrete dual in the field data.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection" port_index="0">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkImageData"/>
        </DataTypeDomain>
        <Documentation>The clustered image (ClusterId array and sites in its field data).</Documentation>
      </InputProperty>
      <InputProperty name="Sites" command="SetInputConnection" port_index="1">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkPolyData"/>
        </DataTypeDomain>
        <Hints>
          <Optional/>
        </Hints>
        <Documentation>Optional: the clustering's sites; by default they are read from the image.</Documentation>
      </InputProperty>
      <DoubleVectorProperty name="BoundarySliverAngle" command="SetBoundarySliverAngle"
                            number_of_elements="1" default_values="10">
        <DoubleRangeDomain name="range" min="0" max="60"/>
        <Documentation>Drop flat boundary tets below this minimal dihedral angle (degrees; 0 keeps them).</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="ComputeDualAgreement" command="SetComputeDualAgreement"
                         number_of_elements="1" default_values="1" panel_visibility="advanced">
        <BooleanDomain name="bool"/>
        <Documentation>Measure how many tets are quadruples of clusters meeting at a grid vertex.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="MaximumRepairVisits" command="SetMaximumRepairVisits"
                         number_of_elements="1" default_values="16" panel_visibility="advanced">
        <IntRangeDomain name="range" min="1" max="1000"/>
        <Documentation>Local repairs per vertex before its star is settled once at the least voxel cost (a fill with one of its materials, or cells dropped to the background); a last resort that only drops cells always terminates.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="CropToDomain" command="SetCropToDomain" number_of_elements="1"
                         default_values="1" panel_visibility="advanced">
        <BooleanDomain name="bool"/>
        <Documentation>Only the domain's bounding box (+ 8 voxels) of the clustered image is read and held in memory.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="NumberOfThreads" command="SetNumberOfThreads"
                         number_of_elements="1" default_values="0" panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" max="1024"/>
        <Documentation>Threads (0: all cores); the result does not depend on it.</Documentation>
      </IntVectorProperty>
      <PropertyGroup label="Mesh">
        <Property name="BoundarySliverAngle"/>
        <Property name="MaximumRepairVisits"/>
      </PropertyGroup>
      <PropertyGroup label="Measures">
        <Property name="ComputeDualAgreement"/>
      </PropertyGroup>
      <PropertyGroup label="Execution">
        <Property name="CropToDomain"/>
        <Property name="NumberOfThreads"/>
      </PropertyGroup>
      <Hints>
        <ShowInMenu category="VoxelTet"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
