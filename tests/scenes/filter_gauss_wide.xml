<!-- The shared filter content (include/filter_content.xml) reconstructed with
     a gaussian filter with stddev 1.0 (twice the default; radius 4 px). Compare with filter_box.xml. -->
<scene version="3.0.0">
    <default name="spp" value="64"/>
    <default name="seed" value="0"/>

    <include filename="include/filter_content.xml"/>

    <sensor type="perspective">
        <float name="fov" value="33"/>
        <transform name="to_world">
            <lookat origin="0.1, 0.05, 5" target="0, 0, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
            <integer name="seed" value="$seed"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="64"/>
            <integer name="height" value="48"/>
            <rfilter type="gaussian">
                <float name="stddev" value="1.0"/>
            </rfilter>
        </film>
    </sensor>
</scene>
