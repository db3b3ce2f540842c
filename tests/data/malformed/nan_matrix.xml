<scene version="3.0.0">
    <sensor type="perspective">
        <transform name="to_world">
            <matrix value="1 0 0 0  0 1 0 0  0 0 1 nan  0 0 0 1"/>
        </transform>
    </sensor>
</scene>
