# Run as a script (cmake -DTYPE_OBJECT_FILE=... -DSTEM=... -P this) right after
# fastddsgen: makes the generated register<STEM>Types() cheap after its first
# call in a process.
#
# Why: fastddsgen 2.3.0 (-typeobject) calls register<STEM>Types() from the
# default constructor of every generated struct, and each call registers every
# type of the file again in Fast DDS's TypeObjectFactory: string-keyed map
# lookups under a mutex, 3.5-5 us per constructed FlightResult, FlightTask or
# WorkerStatus (measured). Readers construct a sample for every take, writers
# and codecs construct more, so it was paid several times per flight on the
# worker and on the coordinator. The registration itself is unchanged; it
# runs again only when the factory instance is a new one (Fast DDS deletes it
# only when its DomainParticipantFactory goes away at exit). Two threads that
# race on the first call both register, which add_type_object allows.
#
# When the generated text is not the expected one (another fastddsgen), the
# file is left as generated, with a warning: correct, only slower.
if(NOT TYPE_OBJECT_FILE OR NOT STEM)
  message(FATAL_ERROR "OnceTypeRegistration.cmake needs -DTYPE_OBJECT_FILE=... -DSTEM=...")
endif()
file(READ "${TYPE_OBJECT_FILE}" text)
set(head "void register${STEM}Types()\n{\n")
string(FIND "${text}" "${head}" at)
if(at EQUAL -1)
  message(WARNING "${TYPE_OBJECT_FILE}: no 'void register${STEM}Types()' as fastddsgen 2.3.0 writes it; "
                  "type registration left as generated (every struct constructor registers every type again)")
  return()
endif()
set(once
"#include <atomic>

static void privflock_register_${STEM}_types_always();

// privflock (cmake/OnceTypeRegistration.cmake): registers once per TypeObjectFactory instance.
void register${STEM}Types()
{
    static std::atomic<eprosima::fastrtps::types::TypeObjectFactory*> registered_in{nullptr};
    eprosima::fastrtps::types::TypeObjectFactory* factory = eprosima::fastrtps::types::TypeObjectFactory::get_instance();
    if (registered_in.load(std::memory_order_acquire) == factory)
    {
        return;
    }
    privflock_register_${STEM}_types_always();
    registered_in.store(factory, std::memory_order_release);
}

static void privflock_register_${STEM}_types_always()
{
")
string(REPLACE "${head}" "${once}" text "${text}")
file(WRITE "${TYPE_OBJECT_FILE}" "${text}")
