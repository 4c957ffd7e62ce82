// SPDX-License-Identifier: MIT
// A tiny test harness for the console tests (no NUnit on a bare Mono): named cases, checks
// that record failures, an exit code that is non-zero when anything failed.
using System;
using System.Collections.Generic;

namespace Cinetrack.Tests
{
    public sealed class TestRun
    {
        readonly List<KeyValuePair<string, Action>> cases = new List<KeyValuePair<string, Action>>();
        int failures;
        string current = "";

        public void Add(string name, Action body) { cases.Add(new KeyValuePair<string, Action>(name, body)); }

        public void Check(bool condition, string what)
        {
            if (condition) return;
            ++failures;
            Console.Error.WriteLine("FAIL [" + current + "]: " + what);
        }

        public void Near(double actual, double expected, double tolerance, string what)
        {
            Check(Math.Abs(actual - expected) <= tolerance,
                  what + ": got " + actual.ToString("R") + ", expected " + expected.ToString("R") + " +- " + tolerance);
        }

        /// <summary>Runs body, which must throw a CinetrackException; returns it (or null).</summary>
        public CinetrackException Throws(Action body, Status status, string mentions, string what)
        {
            try
            {
                body();
            }
            catch (CinetrackException e)
            {
                Check(e.Status == status, what + ": status " + e.Status + ", expected " + status);
                if (mentions != null)
                    Check(e.NativeMessage.Contains(mentions), what + ": message \"" + e.NativeMessage + "\" does not name " + mentions);
                return e;
            }
            Check(false, what + ": no CinetrackException");
            return null;
        }

        public T ThrowsManaged<T>(Action body, string what) where T : Exception
        {
            try
            {
                body();
            }
            catch (T e)
            {
                return e;
            }
            catch (Exception e)
            {
                Check(false, what + ": threw " + e.GetType().Name + " instead of " + typeof(T).Name);
                return null;
            }
            Check(false, what + ": did not throw " + typeof(T).Name);
            return null;
        }

        public int Run()
        {
            foreach (var c in cases)
            {
                current = c.Key;
                int before = failures;
                try
                {
                    c.Value();
                }
                catch (Exception e)
                {
                    ++failures;
                    Console.Error.WriteLine("FAIL [" + c.Key + "]: unexpected " + e);
                }
                Console.WriteLine((failures == before ? "ok    " : "FAILED ") + c.Key);
            }
            Console.WriteLine(failures == 0 ? "all " + cases.Count + " cases passed" : failures + " check(s) failed");
            return failures == 0 ? 0 : 1;
        }
    }
}
