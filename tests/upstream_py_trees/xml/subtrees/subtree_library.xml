<root>
  <BehaviorTree ID="LibraryTree">
    <Sequence name="LibSeq">
      <Producer name="LibProducer" output="{lib_out}"/>
    </Sequence>
  </BehaviorTree>
</root>
