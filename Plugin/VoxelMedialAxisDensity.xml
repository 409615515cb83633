<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="VoxelMedialAxisDensity" class="vtkVoxelMedialAxisDensity"
                 label="VoxelTet Medial Axis Density">
      <Documentation short_help="Density map of a labeled image from its medial axis."
                     long_help="Exact distance to the boundaries between labels, the medial axis, the local feature size, the K-Lipschitz sizing field h and the density rho = h^-5 that makes vtkDiscreteCVDClustering place more vertices in thin parts (Dardenne, Valette et al. 2009, section 4.1).">
        Output: the input image plus the array Density (and Distance, MedialAxis,
        LocalFeatureSize and Size with OutputFeatureArrays), with the association (point or
        cell) of the labels.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkImageData"/>
        </DataTypeDomain>
        <InputArrayDomain name="input_array" attribute_type="any" number_of_components="1"/>
        <Documentation>A labeled image (integer labels, one voxel per point or per cell).</Documentation>
      </InputProperty>
      <StringVectorProperty name="LabelArray" command="SetInputArrayToProcess"
                            number_of_elements="5" element_types="0 0 0 0 2" label="Labels">
        <ArrayListDomain name="array_list" attribute_type="Scalars" input_domain_name="input_array">
          <RequiredProperties>
            <Property name="Input" function="Input"/>
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>The integer label array; every label but BackgroundLabel is an object.</Documentation>
      </StringVectorProperty>
      <DoubleVectorProperty name="Gradation" command="SetGradation" number_of_elements="1"
                            default_values="0.5">
        <DoubleRangeDomain name="range" min="0" max="1000000"/>
        <Documentation>K (> 0): how fast the size may grow away from the boundary (h is K-Lipschitz).</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="Uniform" value="0"/>
        </Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="NumberOfVertices" command="SetNumberOfVertices"
                         number_of_elements="1" default_values="1000">
        <IntRangeDomain name="range" min="1"/>
        <Documentation>Vertex budget the density predicts (it scales Density only; set the clustering's count separately).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="Uniform" command="SetUniform" number_of_elements="1"
                         default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Uniform density (times the user density) instead of the medial-axis sizing.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="MinimumSize" command="SetMinimumSize" number_of_elements="1"
                            default_values="0">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>Lower clamp of the size h in physical units; 0: automatic (the largest voxel spacing).</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="Uniform" value="0"/>
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MaximumSize" command="SetMaximumSize" number_of_elements="1"
                            default_values="0">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>Upper clamp of the size h in physical units; 0: automatic (no upper clamp).</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="Uniform" value="0"/>
        </Hints>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MedialAxisPruning" command="SetMedialAxisPruning"
                            number_of_elements="1" default_values="80" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="180"/>
        <Documentation>Minimum angle (degrees) between the nearest boundary directions of two neighbours for a medial voxel; larger prunes more.</Documentation>
      </DoubleVectorProperty>
      <StringVectorProperty name="UserDensityArrayName" command="SetUserDensityArrayName"
                            number_of_elements="1" default_values="" panel_visibility="advanced">
        <Documentation>Optional painted density array (>= 0, labels' association) that multiplies the density; empty: none.</Documentation>
      </StringVectorProperty>
      <IdTypeVectorProperty name="BackgroundLabel" command="SetBackgroundLabel"
                            number_of_elements="1" default_values="0">
        <Documentation>Label of the voxels outside the domain (any 64-bit integer).</Documentation>
      </IdTypeVectorProperty>
      <IntVectorProperty name="UseIsoValue" command="SetUseIsoValue" number_of_elements="1"
                         default_values="0" panel_visibility="advanced">
        <BooleanDomain name="bool"/>
        <Documentation>For a grey-value image: the domain is where the value is at least IsoValue.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="IsoValue" command="SetIsoValue" number_of_elements="1"
                            default_values="0.5" panel_visibility="advanced">
        <Documentation>Threshold used with UseIsoValue.</Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="UseIsoValue" value="1"/>
        </Hints>
      </DoubleVectorProperty>
      <IntVectorProperty name="CropToDomain" command="SetCropToDomain" number_of_elements="1"
                         default_values="1" panel_visibility="advanced">
        <BooleanDomain name="bool"/>
        <Documentation>Only the domain's bounding box (+ 8 voxels) is computed: time and memory follow the box, not the image. Outside it Distance is -1 and MedialAxis 0 (not computed).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="OutputFeatureArrays" command="SetOutputFeatureArrays"
                         number_of_elements="1" default_values="0" panel_visibility="advanced">
        <BooleanDomain name="bool"/>
        <Documentation>Also output Distance, MedialAxis, LocalFeatureSize and Size (13 bytes per voxel; the clustering reads Density only). Off: the labels and Density.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="NumberOfThreads" command="SetNumberOfThreads"
                         number_of_elements="1" default_values="0" panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" max="1024"/>
        <Documentation>Threads (0: all cores); the result does not depend on it.</Documentation>
      </IntVectorProperty>
      <PropertyGroup label="Sizing">
        <Property name="Gradation"/>
        <Property name="NumberOfVertices"/>
        <Property name="Uniform"/>
        <Property name="MinimumSize"/>
        <Property name="MaximumSize"/>
        <Property name="MedialAxisPruning"/>
        <Property name="UserDensityArrayName"/>
      </PropertyGroup>
      <PropertyGroup label="Domain">
        <Property name="LabelArray"/>
        <Property name="BackgroundLabel"/>
        <Property name="UseIsoValue"/>
        <Property name="IsoValue"/>
      </PropertyGroup>
      <PropertyGroup label="Execution">
        <Property name="CropToDomain"/>
        <Property name="OutputFeatureArrays"/>
        <Property name="NumberOfThreads"/>
      </PropertyGroup>
      <Hints>
        <ShowInMenu category="VoxelTet"/>
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
