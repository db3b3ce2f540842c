<!-- Cornell-box room shared by cbox.xml and cbox_depth3.xml (pulled in with <include>):
     x in [-1, 1], y in [0, 2], z in [-1, 1], open towards +z. Declares the BSDFs "white", "red"
     and "green", which the including scenes reference with <ref id>. -->
<scene version="3.0.0">
    <bsdf type="diffuse" id="white">
        <rgb name="reflectance" value="0.73, 0.71, 0.68"/>
    </bsdf>
    <bsdf type="diffuse" id="red">
        <rgb name="reflectance" value="0.63, 0.065, 0.05"/>
    </bsdf>
    <bsdf type="diffuse" id="green">
        <rgb name="reflectance" value="0.14, 0.45, 0.091"/>
    </bsdf>

    <!-- floor, normal +y -->
    <shape type="rectangle">
        <transform name="to_world">
            <rotate x="1" angle="-90"/>
        </transform>
        <ref id="white"/>
    </shape>
    <!-- ceiling, normal -y -->
    <shape type="rectangle">
        <transform name="to_world">
            <rotate x="1" angle="90"/>
            <translate y="2"/>
        </transform>
        <ref id="white"/>
    </shape>
    <!-- back wall, normal +z -->
    <shape type="rectangle">
        <transform name="to_world">
            <translate value="0, 1, -1"/>
        </transform>
        <ref id="white"/>
    </shape>
    <!-- left wall (x = -1), normal +x -->
    <shape type="rectangle">
        <transform name="to_world">
            <rotate y="1" angle="90"/>
            <translate x="-1" y="1"/>
        </transform>
        <ref id="red"/>
    </shape>
    <!-- right wall (x = +1), normal -x -->
    <shape type="rectangle">
        <transform name="to_world">
            <rotate y="1" angle="-90"/>
            <translate x="1" y="1"/>
        </transform>
        <ref id="green"/>
    </shape>
</scene>
