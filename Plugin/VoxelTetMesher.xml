<ServerManagerConfiguration>
  <!-- One click for the whole chain: a compound proxy (what ParaView's custom filters are)
       of the four VoxelTet filters, with the vertex budget as its main parameter. The
       internal filters keep their defaults except the exposed properties; for other settings
       (a non-zero background label, a label array that is not the active scalars, ...) apply
       the four filters one by one. -->
  <ProxyGroup name="filters">
    <CompoundSourceProxy name="VoxelTetMesher" label="VoxelTet Mesher">
      <Proxy group="filters" type="VoxelMedialAxisDensity" id="1" compound_name="Density"/>
      <Proxy group="filters" type="DiscreteCVDClustering" id="2" compound_name="Clustering">
        <Property name="Input" id="2.Input" number_of_elements="1">
          <Proxy value="1" output_port="0"/>
        </Property>
      </Proxy>
      <Proxy group="filters" type="CVDDualTetrahedralizer" id="3" compound_name="Dual">
        <Property name="Input" id="3.Input" number_of_elements="1">
          <Proxy value="2" output_port="0"/>
        </Property>
      </Proxy>
      <Proxy group="filters" type="TetFlipOptimizer" id="4" compound_name="Optimizer">
        <Property name="Input" id="4.Input" number_of_elements="1">
          <Proxy value="3" output_port="0"/>
        </Property>
        <!-- The clustered image still has the labels: it drives the boundary enhancement. -->
        <Property name="Image" id="4.Image" number_of_elements="1">
          <Proxy value="2" output_port="0"/>
        </Property>
      </Proxy>
      <ExposedProperties>
        <Property name="Input" proxy_name="Density" exposed_name="Input"/>
        <Property name="NumberOfClusters" proxy_name="Clustering" exposed_name="NumberOfVertices"/>
        <Property name="Gradation" proxy_name="Density" exposed_name="Gradation"/>
        <Property name="Seed" proxy_name="Clustering" exposed_name="Seed"/>
        <Property name="TargetQuality" proxy_name="Optimizer" exposed_name="TargetQuality"/>
        <Property name="Smoothing" proxy_name="Optimizer" exposed_name="Smoothing"/>
      </ExposedProperties>
      <OutputPort name="Mesh" proxy="Optimizer" port_index="0"/>
      <Hints>
        <ShowInMenu category="VoxelTet"/>
      </Hints>
    </CompoundSourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
