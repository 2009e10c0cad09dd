<?xml version="1.0" encoding="UTF-8"?>
<!-- The original mission (trees/mission.yaml) written by hand as Groot2 saves a BehaviorTree.CPP 4
     file: reactive and resuming composites, SwitchN state machines, a SubTree with a blackboard of
     its own whose every key is remapped (Idle), SubTrees sharing the board (_autoremap), ports as
     {entry} attributes, parameters as literals, the initial values as the main tree's model. -->
<root BTCPP_format="4" main_tree_to_execute="Mission">
  <BehaviorTree ID="Mission">
    <ReactiveSequence name="Mission">
      <Fallback name="Decide or stop">
        <ReactiveSequence name="Decide">
          <LidarIn name="LIDAR in"/>
          <FlagsIn flags="{flags}"/>
          <GoalHandler readings="{lidar__readings}" direction="{direction}" goals="{goals}"/>
          <ReactiveFallback name="Module">
            <SubTree ID="Idle" name="Idle" flags="{=}" chosen="{module}" out="{goals}"
                     faults__lidar_stale="{=}" faults__tick_late="{=}" faults__link_down="{=}"/>
            <SubTree ID="GoHome" name="GoHome" _autoremap="true"/>
            <SubTree ID="Picking" name="Picking" _autoremap="true"/>
          </ReactiveFallback>
        </ReactiveSequence>
        <Action ID="Set" name="Nothing decided" key="{faults__tree_failed}" value="true"/>
      </Fallback>
      <MotorsOut/>
    </ReactiveSequence>
  </BehaviorTree>

  <BehaviorTree ID="Idle">
    <ReactiveSequence name="Idle">
      <Condition ID="AnyFlag" name="Idle?" flags="armBusy;batteryDead;obstacleWhileTurning"
                 faults="{faults__lidar_stale};{faults__tick_late};{faults__link_down}"/>
      <Set name="module = Idle" key="{chosen}" value="Idle"/>
      <SetGoals turning="0.0" forward="0.0" goals="{out}"/>
    </ReactiveSequence>
  </BehaviorTree>

  <BehaviorTree ID="GoHome">
    <ReactiveSequence name="GoHome">
      <AnyFlag name="GoHome?" flags="basketFull;batteryLow;goHomeRequest"/>
      <Set key="{module}" value="GoHome"/>
      <Switch3 name="GoHome state" variable="{go_home__state}" case_1="INROW" case_2="TURNTOHOME" case_3="OUTOFROW">
        <ReactiveFallback name="In row or at row end">
          <ReactiveSequence name="Follow row">
            <InRow/>
            <ReactiveFallback name="Came out of a turn?">
              <Check key="{direction}" value="0"/>
              <FlipNextTurn/>
            </ReactiveFallback>
            <SetDirection to="straight"/>
          </ReactiveSequence>
          <ReactiveSequence name="Turn home">
            <Compare key="{next_turn}" op="!=" other="{initial_turn}"/>
            <SetDirection to="initial_turn"/>
            <Set key="{go_home__state}" value="TURNTOHOME"/>
          </ReactiveSequence>
          <SetDirection to="next_turn"/>
        </ReactiveFallback>
        <ReactiveFallback name="Headland seen?">
          <Inverter>
            <ReadingInRange feeler="sideFrontOfDirection" above="1000" below="2500"/>
          </Inverter>
          <Set key="{go_home__state}" value="OUTOFROW"/>
        </ReactiveFallback>
        <ReactiveSequence name="Out of the row">
          <Increment name="Count" counter="{go_home__counter}"/>
          <ReactiveFallback name="Heading">
            <ReactiveSequence name="Turn after 900">
              <Check key="{go_home__counter}" op="&gt;" value="900"/>
              <SetDirection to="next_turn"/>
            </ReactiveSequence>
            <SetDirection to="straight"/>
          </ReactiveFallback>
          <ReactiveFallback name="Wrap at 1000">
            <Check key="{go_home__counter}" op="&lt;" value="1000"/>
            <Set key="{go_home__counter}" value="0"/>
          </ReactiveFallback>
        </ReactiveSequence>
        <AlwaysFailure/>
      </Switch3>
    </ReactiveSequence>
  </BehaviorTree>

  <BehaviorTree ID="Picking">
    <ReactiveSequence name="Picking">
      <Set key="{module}" value="Picking"/>
      <Switch2 name="Picking state" variable="{picking__state}" case_1="STRAIGHT" case_2="TURNING">
        <ReactiveSequence name="Straight">
          <SetDirection to="straight"/>
          <ReactiveFallback name="Still in a row?">
            <InRow/>
            <Set key="{picking__state}" value="TURNING"/>
          </ReactiveFallback>
        </ReactiveSequence>
        <ReactiveSequence name="Turning">
          <SetDirection to="next_turn"/>
          <ReactiveFallback name="Back in a row?">
            <Inverter>
              <InRow/>
            </Inverter>
            <ReactiveSequence name="Count it">
              <FlipNextTurn/>
              <Increment name="Count row" counter="{rows_picked}"/>
              <Set key="{picking__state}" value="STRAIGHT"/>
            </ReactiveSequence>
          </ReactiveFallback>
        </ReactiveSequence>
        <AlwaysFailure/>
      </Switch2>
    </ReactiveSequence>
  </BehaviorTree>

  <TreeNodesModel>
    <SubTree ID="Mission">
      <inout_port name="direction" type="int" default="0"/>
      <inout_port name="next_turn" type="int" default="1"/>
      <inout_port name="initial_turn" type="int" default="1"/>
      <inout_port name="rows_picked" type="int" default="0"/>
      <inout_port name="go_home__state" type="std::string" default="INROW"/>
      <inout_port name="go_home__counter" type="int" default="0"/>
      <inout_port name="picking__state" type="std::string" default="STRAIGHT"/>
    </SubTree>
    <SubTree ID="Idle">
      <input_port name="flags"/>
      <output_port name="chosen"/>
      <output_port name="out"/>
    </SubTree>
  </TreeNodesModel>
</root>
