<scene version="3.0.0">
    <sensor type="perspective">
        <film type="hdrfilm">
            <integer name="width" value="0"/>
            <integer name="height" value="576"/>
        </film>
    </sensor>
</scene>
