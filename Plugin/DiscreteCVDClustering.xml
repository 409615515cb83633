<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="DiscreteCVDClustering" class="vtkDiscreteCVDClustering"
                 label="VoxelTet Discrete CVD Clustering">
      <Documentation short_help="Cluster the voxels of a labeled image into N CVD cells."
                     long_help="Groups the domain voxels into NumberOfClusters connected clusters minimising the centroidal Voronoi energy, with sites constrained onto the boundaries between labels (Dardenne, Valette et al. 2009).">
        Output 0: the image with ClusterId and VoxelClass, and the sites in its field data.
        Output 1: the sites as points with SiteClass, SiteLabels and SiteEnergy.
      </Documentation>
      <OutputPort name="Clustered Image" index="0"/>
      <OutputPort name="Sites" index="1"/>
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
      <IntVectorProperty name="NumberOfClusters" command="SetNumberOfClusters"
                         number_of_elements="1" default_values="1000">
        <IntRangeDomain name="range" min="1"/>
        <Documentation>The vertex budget: number of clusters (mesh vertices).</Documentation>
      </IntVectorProperty>
      <IdTypeVectorProperty name="BackgroundLabel" command="SetBackgroundLabel"
                            number_of_elements="1" default_values="0">
        <Documentation>Label of the voxels outside the domain (any 64-bit integer).</Documentation>
      </IdTypeVectorProperty>
      <IntVectorProperty name="ConstrainBoundarySites" command="SetConstrainBoundarySites"
                         number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>Put the sites of boundary clusters on the boundary (paper eq. 11).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="KeepAllComponents" command="SetKeepAllComponents"
                         number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Give every connected component at least one site, however small (the budget is raised when needed). Off: components smaller than a mean cluster are left out and named in a warning.</Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="DensityArrayName" command="SetDensityArrayName"
                            number_of_elements="1" default_values="" panel_visibility="advanced">
        <Documentation>Per-voxel density array; empty: the Density array if present, else uniform.</Documentation>
      </StringVectorProperty>
      <IntVectorProperty name="MaximumNumberOfPasses" command="SetMaximumNumberOfPasses"
                         number_of_elements="1" default_values="200" panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" max="100000"/>
        <Documentation>Budget of swap passes per level (it usually converges earlier).</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="EnergyTolerance" command="SetEnergyTolerance"
                            number_of_elements="1" default_values="0.0003" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="1"/>
        <Documentation>A level's passes end when the energy decreased by at most this fraction over the last 5 passes (0: only a pass without moves or the budget ends them).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="SiteTolerance" command="SetSiteTolerance"
                            number_of_elements="1" default_values="0.02" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="1"/>
        <Documentation>A level's passes end when its sites moved by at most this fraction of their clusters' size per pass, root mean square over the clusters and the last 5 passes (0: only the energy tolerance, a pass without moves or the budget end them).</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="JunctionClusterFraction" command="SetJunctionClusterFraction"
                            number_of_elements="1" default_values="0.8" panel_visibility="advanced">
        <DoubleRangeDomain name="range" min="0" max="1"/>
        <Documentation>Where labels meet, no cluster is expected smaller than this fraction of the mean cluster (domain voxels / number of clusters): a coarse budget spreads its sites nearly evenly there. 0: the density's own sizes, which keeps thin parts inside a thick label (vessels in a CT body) at a coarse budget.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="Seed" command="SetSeed" number_of_elements="1" default_values="0"
                         panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" max="2147483647"/>
        <Documentation>Seed of the random initialisation (same seed, same clusters).</Documentation>
      </IntVectorProperty>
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
        <Documentation>Only the domain's bounding box (+ 8 voxels) is clustered: time and memory follow the box, not the image. Not bitwise the clustering of the whole image (slabs and coordinates follow the extent).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="NumberOfThreads" command="SetNumberOfThreads"
                         number_of_elements="1" default_values="0" panel_visibility="advanced">
        <IntRangeDomain name="range" min="0" max="1024"/>
        <Documentation>Threads (0: all cores); the result does not depend on it.</Documentation>
      </IntVectorProperty>
      <PropertyGroup label="Clustering">
        <Property name="NumberOfClusters"/>
        <Property name="ConstrainBoundarySites"/>
        <Property name="KeepAllComponents"/>
        <Property name="DensityArrayName"/>
        <Property name="MaximumNumberOfPasses"/>
        <Property name="EnergyTolerance"/>
        <Property name="SiteTolerance"/>
        <Property name="JunctionClusterFraction"/>
        <Property name="Seed"/>
      </PropertyGroup>
      <PropertyGroup label="Domain">
        <Property name="LabelArray"/>
        <Property name="BackgroundLabel"/>
        <Property name="UseIsoValue"/>
        <Property name="IsoValue"/>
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
